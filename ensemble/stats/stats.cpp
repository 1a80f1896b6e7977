#include "ensemble/stats/stats.hpp"

#include "ensemble/quantities/quantities.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <cmath>

namespace sdem {

double student_t_quantile(double level, double dof) {
  const boost::math::students_t_distribution<double> t(dof);
  return boost::math::quantile(boost::math::complement(t, 0.5 * (1.0 - level)));
}

SampleStats sample_stats(const std::vector<double>& x, double level) {
  SampleStats s;
  s.n = x.size();
  if (s.n == 0) return s;
  // Two-pass mean and variance (stable).
  double sum = 0.0;
  for (double v : x) sum += v;
  s.mean = sum / static_cast<double>(s.n);
  if (s.n < 2) return s;  // sd and interval undefined
  double ss = 0.0;
  for (double v : x) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(s.n - 1));
  const double half =
      student_t_quantile(level, static_cast<double>(s.n - 1)) * s.sd / std::sqrt(static_cast<double>(s.n));
  s.lower = s.mean - half;
  s.upper = s.mean + half;
  return s;
}

bool clip_to_range(double& lower, double& upper, Range range) noexcept {
  if (range == Range::real) return false;
  bool moved = false;
  if (lower < 0.0) lower = 0.0, moved = true;
  if (range == Range::unit_interval && upper > 1.0) upper = 1.0, moved = true;
  return moved;
}

}  // namespace sdem
