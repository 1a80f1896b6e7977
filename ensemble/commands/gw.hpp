#pragma once
/// `sdem gw` and `sdem gw-table`: the Greenwood-Williamson solver of engine/gw on the command
/// line (P*, iterations, profiles; dense tables for the law's gw-solver coefficient source).
#include "engine/gw/table.hpp"

#include <ostream>
#include <string>

namespace sdem {

struct GwOptions {
  std::string model = "modified";  ///< modified or classic
  double mu = 10.0;                ///< eq. 18 [-]
  double alpha_prime = 0.0;        ///< delta / sigma [-]
  bool profile = false;            ///< CSV profile instead of the summary
  bool json = false;               ///< one JSON object
  int cells = gw::SolverOptions{}.cells;
  double extent = gw::SolverOptions{}.extent;  ///< [sigma]
};

/// Solves once and writes the summary, the JSON object or the profile CSV. InputError for bad options.
void write_gw(const GwOptions& options, std::ostream& out);

struct GwTableOptions {
  gw::TableGrid grid;
  int cells = gw::SolverOptions{}.cells;
  int threads = 1;
  std::string out;  ///< written to out.part, then renamed: never half-written
  bool quiet = false;
};

/// The command line that reproduces a table (recorded in its header).
std::string gw_table_command(const GwTableOptions& options);

/// Computes the table and writes it. Prints progress to stderr unless quiet.
void write_gw_table(const GwTableOptions& options);

}  // namespace sdem
