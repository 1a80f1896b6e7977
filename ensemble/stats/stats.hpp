#pragma once
/// Statistics of a sample: mean, standard deviation, and the Student-t confidence interval of
/// the mean (Boost.Math quantiles). docs/STATISTICS.md.
#include <cstddef>
#include <limits>
#include <vector>

namespace sdem {

enum class Range;  // ensemble/quantities/quantities.hpp

inline constexpr double kUndefined = std::numeric_limits<double>::quiet_NaN();

struct SampleStats {
  std::size_t n = 0;
  double mean = kUndefined;   ///< NaN for n = 0
  double sd = kUndefined;     ///< sample standard deviation (n - 1); NaN (undefined) for n < 2
  double lower = kUndefined;  ///< confidence interval of the mean; NaN (undefined) for n < 2
  double upper = kUndefined;
  double half_width() const noexcept { return 0.5 * (upper - lower); }
  bool clipped = false;  ///< the interval was clipped to the quantity's range (clip_to_range)
};

/// level: confidence level in (0, 1), e.g. 0.95.
SampleStats sample_stats(const std::vector<double>& x, double level = 0.95);
/// Clips an interval of a quantity bounded by definition to its range (docs/STATISTICS.md,
/// "Intervals inside their bounds"): [0, 1] for Range::unit_interval (shares, fractions,
/// porosity), [0, inf) for Range::non_negative. A true value lies in the range, so clipping never
/// removes it: the coverage is the interval's own. True when it moved a bound; NaN stays NaN.
bool clip_to_range(double& lower, double& upper, Range range) noexcept;

/// Two-sided Student-t quantile t_{(1+level)/2, dof}.
double student_t_quantile(double level, double dof);

}  // namespace sdem
