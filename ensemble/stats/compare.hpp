#pragma once
/// `sdem compare`: paired differences B - A between two cases over the replicates both have
/// (the paired design gives replicate r the same sizes and positions in every case), with the
/// Student-t interval of the mean difference; for a recorded quantity per grid point, for a
/// scalar once.
#include "ensemble/stats/stats.hpp"

#include <map>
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
/// A quantity's values to compare: (stage, x) -> case -> replicate -> value ((0, 0) for a scalar).
using PairedValues = std::map<std::pair<int, double>, std::map<int, std::map<int, double>>>;

/// The paired differences B - A at each (stage, x) of `values`.
PairedComparison paired_differences(const PairedValues& values, int case_a, int case_b, double level, bool curve);

/// CSV: `[stage,x,]n,mean_difference,sd,lower,upper`.
void write_comparison(const PairedComparison& comparison, std::ostream& out);

}  // namespace sdem
