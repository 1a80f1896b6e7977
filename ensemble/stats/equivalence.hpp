#pragma once
/// Equivalence of a faster protocol to a baseline, as evidence rather than assumption: two
/// one-sided tests (TOST, Schuirmann 1987) at level alpha on the paired differences of each
/// quantity, with a margin of a fraction (default one half) of the baseline's replicate standard
/// deviation; settings tested in a fixed sequence (slowest first), the sequence stopping at the
/// first setting that is not shown equivalent. docs/STATISTICS.md, "Equivalence".
#include "ensemble/stats/stats.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace sdem {

/// One quantity at one point, for one setting against the baseline.
struct EquivalenceCheck {
  std::string quantity;
  double x = 0.0;                       ///< axial strain of a recorded quantity's point (0 for a scalar) [-]
  bool log = false;                     ///< compared as ln(value): differences are relative
  std::size_t n = 0;                    ///< replicates both have
  double mean_difference = kUndefined;  ///< setting - baseline (of the logs when `log`)
  double lower = kUndefined;            ///< the (1 - 2 alpha) interval of the mean difference
  double upper = kUndefined;
  double baseline_sd = kUndefined;  ///< the baseline's replicate sd (of the logs when `log`)
  double resolution = 0.0;          ///< the smallest difference a specimen can show (a share's one contact; 0: none)
  double margin = kUndefined;       ///< max(fraction x baseline_sd, resolution)
  bool equivalent = false;          ///< lower > -margin and upper < margin
};

/// The checks of one setting.
struct SettingVerdict {
  int case_index = 0;
  std::string label;        ///< its parameters
  bool tested = false;      ///< false: after a setting in the sequence that failed
  bool equivalent = false;  ///< every check passed
  std::vector<EquivalenceCheck> checks;
};

/// Values of one quantity: replicate -> value.
using ReplicateValues = std::map<int, double>;

/// TOST on the replicates both maps have. `margin_fraction` of the baseline's sd (over all its
/// replicates) is the margin, or `resolution` where that is larger: a quantity that moves in
/// steps (a share, by one contact of the specimen) cannot be asked to agree more closely than
/// one step, and a baseline of zero spread would otherwise leave a margin of zero. Fewer than 2
/// pairs, or a non-positive value on a log scale, is not equivalent.
EquivalenceCheck equivalence_check(const std::string& quantity, double x, bool log, const ReplicateValues& baseline,
                                   const ReplicateValues& setting, double alpha, double margin_fraction,
                                   double resolution = 0.0);

/// The fixed sequence: each setting in order is tested until one is not equivalent; the rest
/// are marked untested. Returns the index of the last equivalent setting in the order, or -1.
int apply_fixed_sequence(std::vector<SettingVerdict>& settings);

/// As `sdem equivalence` prints it: "table" or "json".
void write_equivalence(const std::vector<SettingVerdict>& settings, const std::string& baseline_label, double alpha,
                       double margin_fraction, const std::string& format, std::ostream& out);
nlohmann::json equivalence_json(const std::vector<SettingVerdict>& settings, const std::string& baseline_label,
                                double alpha, double margin_fraction);

}  // namespace sdem
