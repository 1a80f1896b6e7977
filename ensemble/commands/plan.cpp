// sdem plan: from a pilot database, per case the realisations a target half-width needs and the
// CPU time they cost (ensemble/stats/stopping.hpp).
#include "ensemble/commands/command.hpp"

#include "ensemble/analysis/analysis.hpp"

#include <iostream>
#include <memory>

namespace sdem::cli {

void add_plan_command(CLI::App& app, CommandContext&) {
  auto o = std::make_shared<PlanOptions>();
  auto* pn = app.add_subcommand("plan",
                                "From a pilot database: per case the realisations a target half-width needs "
                                "and the CPU time they cost");
  pn->add_option("--db", o->database, "Pilot result database")->required();
  pn->add_option("--quantity", o->quantity, "A scalar or a recorded quantity (every loading-stage grid point)")
      ->required();
  auto* absolute = pn->add_option("--half-width", o->half_width, "Target half-width, in the quantity's unit");
  auto* relative = pn->add_option("--relative-half-width", o->relative_half_width,
                                  "Target half-width as a fraction of the largest |mean|");
  absolute->excludes(relative);
  pn->add_option("--kind", o->kind, "mean or simultaneous")->capture_default_str();
  pn->add_option("--level", o->level, "Confidence level")->capture_default_str();
  pn->add_option("--format", o->format, "table or json")->capture_default_str();
  pn->callback([o, absolute, relative] {
    if (absolute->count() + relative->count() != 1)
      throw InputError("plan: give --half-width H or --relative-half-width R");
    write_plan(*o, std::cout);
  });
}

}  // namespace sdem::cli
