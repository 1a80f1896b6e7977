#pragma once
/// Statistics of a sample: mean, standard deviation, and the Student-t confidence interval of
/// the mean (Boost.Math quantiles).
#include <cstddef>
#include <vector>

namespace sdem {

struct SampleStats {
  std::size_t n = 0;
  double mean = 0.0;
  double sd = 0.0;     ///< sample standard deviation (n - 1); 0 for n < 2
  double lower = 0.0;  ///< confidence interval of the mean; = mean for n < 2
  double upper = 0.0;
};

/// level: confidence level in (0, 1), e.g. 0.95.
SampleStats sample_stats(const std::vector<double>& x, double level = 0.95);
/// Two-sided Student-t quantile t_{(1+level)/2, dof}.
double student_t_quantile(double level, double dof);

}  // namespace sdem
