// sdem summary: per case the realisations done and failed, the stopping rule's outcome and each
// scalar's mean, sd and confidence interval (ensemble/stats/summary.hpp).
#include "ensemble/commands/command.hpp"

#include "ensemble/analysis/analysis.hpp"

#include <iostream>
#include <memory>

namespace sdem::cli {

void add_summary_command(CLI::App& app, CommandContext&) {
  struct Options {
    std::string db, format = "table";
  };
  auto o = std::make_shared<Options>();
  auto* su =
      app.add_subcommand("summary", "Per case: realisations done / failed, and mean, sd, 95 % CI of each scalar");
  su->add_option("--db", o->db, "Result database")->required();
  su->add_option("--format", o->format, "table, csv or json")->capture_default_str();
  su->callback([o] { write_summary(o->db, o->format, std::cout, std::cerr); });
}

}  // namespace sdem::cli
