#pragma once
/// Statistics of a sample: mean, standard deviation, and the Student-t confidence interval of
/// the mean (Boost.Math quantiles). docs/STATISTICS.md.
#include <cstddef>
#include <limits>
#include <vector>

namespace sdem {

inline constexpr double kUndefined = std::numeric_limits<double>::quiet_NaN();

struct SampleStats {
  std::size_t n = 0;
  double mean = kUndefined;   ///< NaN for n = 0
  double sd = kUndefined;     ///< sample standard deviation (n - 1); NaN (undefined) for n < 2
  double lower = kUndefined;  ///< confidence interval of the mean; NaN (undefined) for n < 2
  double upper = kUndefined;
  double half_width() const noexcept { return 0.5 * (upper - lower); }
};

/// level: confidence level in (0, 1), e.g. 0.95.
SampleStats sample_stats(const std::vector<double>& x, double level = 0.95);
/// Two-sided Student-t quantile t_{(1+level)/2, dof}.
double student_t_quantile(double level, double dof);

}  // namespace sdem
