#pragma once
/// `sdem compare`: paired differences B - A between two cases over the replicates both have
/// (the paired design gives replicate r the same sizes and positions in every case), with the
/// Student-t interval of the mean difference; for a recorded quantity per grid point, for a
/// scalar once.
#include "ensemble/stats/stats.hpp"
#include "ensemble/store/sqlite.hpp"

#include <ostream>
#include <string>
#include <vector>

namespace sdem {

struct PairedDifference {
  int stage = 0;      ///< a recorded quantity's stage (0 for a scalar)
  double x = 0.0;     ///< its grid point (0 for a scalar)
  SampleStats stats;  ///< of B - A over the replicates both cases have
};
struct PairedComparison {
  bool curve = false;  ///< a recorded quantity (one point per grid point), not a scalar
  std::vector<PairedDifference> points;
};
/// The paired differences B - A; InputError for a quantity that is neither recorded nor a scalar.
PairedComparison paired_differences(sql::Database& db, const std::string& quantity, int case_a, int case_b,
                                    double level);

void write_comparison(const std::string& db_path, const std::string& quantity, int case_a, int case_b, double level,
                      std::ostream& out);

}  // namespace sdem
