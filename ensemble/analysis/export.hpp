#pragma once
/// `sdem export`: one row per realisation, ready for pandas, OpenTURNS or SALib (docs/ANALYSIS.md):
/// the case index, the case's parameters (one column per swept or designed pointer), the
/// replicate (and, with a nested replication, its packing and roughness draw), status, seed, every
/// scalar, and every recorded quantity at the chosen grid points. Values at full precision (17
/// significant digits): the export holds the database's bits.
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace sdem {

struct ExportOptions {
  std::string db;
  std::string format = "csv";  ///< csv or json (an array of one object per realisation)
  /// Grid points: "X" (the first stage of a realisation recorded at axial strain X) or "STAGE:X";
  /// a column per recorded quantity, named QUANTITY@X (as given).
  std::vector<std::string> at;
};

/// A grid point of `--at`: "X" (stage -1: a realisation's first stage recorded at axial strain X) or
/// "STAGE:X"; with `stage_required`, only the second. InputError naming --at otherwise.
std::pair<int, double> parse_grid_point(const std::string& at, bool stage_required);

/// InputError for a format or grid point the database does not have (naming the option).
void write_export(const ExportOptions& o, std::ostream& out);

}  // namespace sdem
