// sdem trend: a quantity against one swept or designed parameter, with intervals: per level the
// mean and the paired difference against a baseline, and a fitted response (ensemble/stats/trend.hpp).
#include "ensemble/commands/command.hpp"

#include "ensemble/analysis/trend.hpp"

#include <iostream>
#include <memory>

namespace sdem::cli {

void add_trend_command(CLI::App& app, CommandContext&) {
  auto o = std::make_shared<TrendOptions>();
  auto fit = std::make_shared<int>(0);
  auto* tr = app.add_subcommand("trend",
                                "A quantity against one parameter: per value the mean and the paired difference "
                                "against a baseline, with intervals; or a fitted polynomial with its band "
                                "(docs/STATISTICS.md, \"Trends\")");
  tr->add_option("--db", o->db, "Result database")->required();
  tr->add_option("--quantity", o->quantity, "A scalar, or a recorded quantity with --at")->required();
  tr->add_option("--over", o->over, "The parameter, as the sweep or design names it, e.g. /roughness/relative")
      ->required();
  tr->add_option("--at", o->at,
                 "STAGE:X: a recorded quantity at this grid point of stage STAGE (exact; no interpolation)");
  tr->add_option("--baseline", o->baseline,
                 "A case: its value of --over is each group's baseline of the paired differences (default: each "
                 "group's lowest value)");
  tr->add_option("--level", o->level, "Confidence level")->capture_default_str();
  auto* degree = tr->add_option("--fit", *fit,
                                "Fit a polynomial of this degree (1-5; 0: none) over every case, the replicate as a "
                                "block; default 2 for a study with a design, else 0");
  tr->add_flag("--log-x", o->log_x, "Fit against log10 of the parameter");
  tr->add_option("--format", o->format, "csv (the levels, or with a fit its band) or json (both)")
      ->capture_default_str();
  tr->callback([o, fit, degree] {
    if (degree->count()) o->fit_degree = *fit;
    write_trend(*o, std::cout);
  });
}

}  // namespace sdem::cli
