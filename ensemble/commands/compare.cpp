// sdem compare: paired differences B - A between two cases over the replicates both have
// (ensemble/stats/compare.hpp).
#include "ensemble/commands/command.hpp"

#include "ensemble/analysis/analysis.hpp"

#include <iostream>
#include <memory>
#include <vector>

namespace sdem::cli {

void add_compare_command(CLI::App& app, CommandContext&) {
  struct Options {
    std::string db, quantity;
    std::vector<int> cases;
    double level = 0.95;
  };
  auto o = std::make_shared<Options>();
  auto* cm = app.add_subcommand(
      "compare", "Paired differences B - A between two cases over the same replicates, with their interval");
  cm->add_option("--db", o->db, "Result database")->required();
  cm->add_option("--quantity", o->quantity, "A recorded quantity (per grid point) or a scalar")->required();
  cm->add_option("--case", o->cases, "Case A, then case B")->required()->expected(2);
  cm->add_option("--level", o->level, "Confidence level")->capture_default_str();
  cm->callback([o] { write_comparison(o->db, o->quantity, o->cases.at(0), o->cases.at(1), o->level, std::cout); });
}

}  // namespace sdem::cli
