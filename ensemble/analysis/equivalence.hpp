#pragma once
/// `sdem equivalence`: whether faster settings give the baseline's answers, by the two one-sided
/// tests of ensemble/stats/equivalence.hpp on the quantities a protocol must not move: the
/// porosity, coordination and case shares after preparation, and the axial and mean stress at
/// axial strains of 5, 10 and 20 % (on a log scale: relative differences). Either the cases of one
/// database against its baseline case (a study such as studies/rate-sensitivity.json, whose
/// cases are settings from the slowest to the fastest), or each case of one database against the
/// same case of another (`--against`: the same study run by another build).
#include "ensemble/stats/equivalence.hpp"

#include <ostream>
#include <string>
#include <vector>

namespace sdem {

struct EquivalenceOptions {
  std::string db;
  std::string against;                             ///< empty: cases of `db` against its case `baseline`
  int baseline = 0;                                ///< the baseline case (without `against`)
  std::vector<int> cases;                          ///< the settings in their sequence; empty: every other case by index
  double alpha = 0.05;                             ///< of each one-sided test [-]
  double margin = 0.5;                             ///< the margin as a fraction of the baseline's replicate sd [-]
  std::vector<double> strains = {0.05, 0.1, 0.2};  ///< where the stresses are compared [-]
  std::string format = "table";
};

/// The verdicts, in the sequence (with `against`: every case tested on its own).
std::vector<SettingVerdict> equivalence_verdicts(const EquivalenceOptions& options);
void write_equivalence(const EquivalenceOptions& options, std::ostream& out);

}  // namespace sdem
