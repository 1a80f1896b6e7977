#include "ensemble/stats/simultaneous.hpp"

#include "ensemble/stats/stats.hpp"

#include <boost/math/distributions/students_t.hpp>
#include <boost/math/tools/roots.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sdem {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kMinEulerReplicates = 3;

// Upper tail P(t_dof >= c).
double t_tail(double c, double dof) {
  const boost::math::students_t_distribution<double> t(dof);
  return boost::math::cdf(boost::math::complement(t, c));
}

}  // namespace

double euler_t_exceedance(double c, double dof, double length) {
  const double density = length / (2.0 * kPi) * std::pow(1.0 + c * c / dof, -0.5 * (dof - 1.0));
  return 2.0 * (t_tail(c, dof) + density);
}

bool zero_spread(const double* v, std::size_t n, std::size_t stride) {
  if (n < 2) return true;
  double mean = 0.0;
  for (std::size_t i = 0; i < n; ++i) mean += v[i * stride];
  mean /= static_cast<double>(n);
  double dev = 0.0;
  for (std::size_t i = 0; i < n; ++i) dev = std::max(dev, std::abs(v[i * stride] - mean));
  return dev <= 64.0 * std::numeric_limits<double>::epsilon() * std::abs(mean) + std::numeric_limits<double>::min();
}

double residual_length(const Eigen::MatrixXd& y) {
  const Eigen::Index m = y.cols();
  if (m < 2 || y.rows() < 2) return 0.0;
  Eigen::MatrixXd u = y.rowwise() - y.colwise().mean();
  for (Eigen::Index j = 0; j < m; ++j) {
    const double norm = u.col(j).norm();
    u.col(j) /= norm;
  }
  double length = 0.0;
  for (Eigen::Index j = 0; j + 1 < m; ++j) {
    const double chord = std::min(2.0, (u.col(j + 1) - u.col(j)).norm());
    length += 2.0 * std::asin(0.5 * chord);
  }
  return length;
}

CriticalValue simultaneous_critical_value(int n, int m, double length, double level) {
  CriticalValue out;
  out.replicates = n;
  out.points = m;
  out.length = length;
  const double dof = n - 1.0;
  const double alpha = 1.0 - level;
  out.pointwise = student_t_quantile(level, dof);
  if (m <= 1) {
    out.method = "pointwise-t";
    out.value = out.pointwise;
    out.bonferroni = out.pointwise;
    return out;
  }
  out.bonferroni = student_t_quantile(1.0 - alpha / m, dof);
  out.method = "bonferroni-t";
  out.value = out.bonferroni;
  // With two replicates the unit residual vectors are +-(1, -1)/sqrt(2): they carry no
  // information on the length of the process, so the bound is not estimable.
  if (n < kMinEulerReplicates) return out;
  // The Euler-characteristic bound decreases in c; where it is already below alpha at the
  // Bonferroni value, solve bound(c) = alpha between the pointwise and the Bonferroni value.
  const auto excess = [&](double c) { return euler_t_exceedance(c, dof, length) - alpha; };
  if (excess(out.bonferroni) >= 0.0) return out;
  double lo = out.pointwise, hi = out.bonferroni;
  if (excess(lo) <= 0.0) {  // cannot happen for L1 >= 0 (the bound is >= alpha at the pointwise c)
    out.method = "euler-t";
    out.value = lo;
    return out;
  }
  boost::uintmax_t iterations = 200;
  const auto r =
      boost::math::tools::toms748_solve(excess, lo, hi, boost::math::tools::eps_tolerance<double>(40), iterations);
  out.method = "euler-t";
  out.value = std::clamp(0.5 * (r.first + r.second), out.pointwise, out.bonferroni);
  return out;
}

CriticalValue simultaneous_critical_value(const Eigen::MatrixXd& curves, double level) {
  return simultaneous_critical_value(static_cast<int>(curves.rows()), static_cast<int>(curves.cols()),
                                     residual_length(curves), level);
}

}  // namespace sdem
