// sdem export: one row per realisation with its case's parameters, scalars and chosen curve
// points, for pandas, OpenTURNS or SALib (ensemble/analysis/export.hpp, docs/ANALYSIS.md).
#include "ensemble/commands/command.hpp"

#include "ensemble/analysis/export.hpp"

#include <iostream>
#include <memory>
#include <sstream>

namespace sdem::cli {

void add_export_command(CLI::App& app, CommandContext&) {
  auto o = std::make_shared<ExportOptions>();
  auto* ex = app.add_subcommand("export",
                                "One row per realisation: case, its parameters, replicate, status, seed, every "
                                "scalar and every recorded quantity at the --at grid points (docs/ANALYSIS.md)");
  ex->add_option("--db", o->db, "Result database")->required();
  ex->add_option("--format", o->format, "csv or json (an array of one object per realisation)")->capture_default_str();
  ex->add_option("--at", o->at,
                 "Grid points X or STAGE:X (axial strain), each giving a column QUANTITY@X per recorded quantity");
  ex->callback([o] {
    std::ostringstream text;  // whole or nothing: an error leaves no half-written table on stdout
    write_export(*o, text);
    std::cout << text.str();
  });
}

}  // namespace sdem::cli
