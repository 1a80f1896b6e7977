#include "ensemble/stats/coverage.hpp"

#include "ensemble/io/random_stream.hpp"
#include "ensemble/stats/conformal.hpp"
#include "ensemble/stats/simultaneous.hpp"
#include "ensemble/stats/stats.hpp"

#include <Eigen/Core>

#include <cmath>
#include <vector>

namespace sdem {
namespace {

constexpr double kPi = 3.14159265358979323846;

double true_mean(double x) { return 0.40 - 0.05 * x + 0.01 * std::sin(3.0 * x); }

// One synthetic curve into `row`.
void draw_curve(const CoverageModel& m, RandomStream& rs, Eigen::RowVectorXd& row) {
  row.resize(m.points);
  const double offset = m.skewed ? m.offset_sd * (-std::log(rs.uniform()) - 1.0) : m.offset_sd * rs.normal();
  // Random Fourier series, weights 1/k, scaled to unit variance at every x.
  std::vector<double> a(m.modes), b(m.modes);
  double norm = 0.0;
  for (int k = 0; k < m.modes; ++k) {
    a[k] = rs.normal() / (k + 1.0);
    b[k] = rs.normal() / (k + 1.0);
    norm += 1.0 / ((k + 1.0) * (k + 1.0));
  }
  norm = std::sqrt(norm);
  for (int j = 0; j < m.points; ++j) {
    const double x = m.points > 1 ? static_cast<double>(j) / (m.points - 1) : 0.0;
    double w = 0.0;
    for (int k = 0; k < m.modes; ++k) {
      const double phase = kPi * (k + 1) * x;  // half periods: the ends are not tied
      w += a[k] * std::cos(phase) + b[k] * std::sin(phase);
    }
    row(j) = true_mean(x) + offset + m.wiggle_sd * w / norm;
  }
}

}  // namespace

double CoverageResult::standard_error(double p) const {
  return replications > 0 ? std::sqrt(p * (1.0 - p) / replications) : 0.0;
}

CoverageResult coverage(const CoverageModel& model, int n, int replications, double level, std::uint64_t seed) {
  CoverageResult out;
  out.n = n;
  out.replications = replications;
  const int m = model.points;
  Eigen::MatrixXd y(n, m);
  Eigen::RowVectorXd fresh(m), curve(m);
  const double t = student_t_quantile(level, n - 1.0);
  long covered_points = 0, predicted_points = 0, simultaneous = 0;
  for (int rep = 0; rep < replications; ++rep) {
    RandomStream rs(seed, model.skewed ? 1u : 0u, static_cast<std::uint32_t>(rep), StreamId::other);
    for (int i = 0; i < n; ++i) {
      draw_curve(model, rs, curve);
      y.row(i) = curve;
    }
    draw_curve(model, rs, fresh);
    const Eigen::RowVectorXd mean = y.colwise().mean();
    const Eigen::RowVectorXd sd = ((y.rowwise() - mean).array().square().colwise().sum() / (n - 1.0)).sqrt();
    const CriticalValue c = simultaneous_critical_value(y, level);
    ++out.methods[c.method];
    out.mean_critical += c.value / replications;
    out.mean_bonferroni += c.bonferroni / replications;
    bool all = true;
    for (int j = 0; j < m; ++j) {
      const double x = m > 1 ? static_cast<double>(j) / (m - 1) : 0.0;
      const double se = sd(j) / std::sqrt(static_cast<double>(n));
      const double err = std::abs(mean(j) - true_mean(x));
      if (err <= t * se) ++covered_points;
      if (err > c.value * se) all = false;
      if (std::abs(fresh(j) - mean(j)) <= t * sd(j) * std::sqrt(1.0 + 1.0 / n)) ++predicted_points;
    }
    if (all) ++simultaneous;
  }
  out.simultaneous = static_cast<double>(simultaneous) / replications;
  out.pointwise = static_cast<double>(covered_points) / (static_cast<double>(replications) * m);
  out.prediction = static_cast<double>(predicted_points) / (static_cast<double>(replications) * m);
  return out;
}

double StoppingCoverage::standard_error() const {
  return replications > 0 ? std::sqrt(coverage * (1.0 - coverage) / replications) : 0.0;
}

StoppingCoverage stopping_coverage(const CoverageModel& model, int minimum, int maximum, double half_width,
                                   int replications, double level, std::uint64_t seed) {
  StoppingCoverage out;
  out.replications = replications;
  const int m = model.points;
  Eigen::RowVectorXd curve(m);
  long covered = 0, exhausted = 0, total_n = 0;
  for (int rep = 0; rep < replications; ++rep) {
    RandomStream rs(seed, 2u + (model.skewed ? 1u : 0u), static_cast<std::uint32_t>(rep), StreamId::other);
    Eigen::MatrixXd y(0, m);
    bool covers = false, met = false;
    for (int n = 1; n <= maximum; ++n) {
      draw_curve(model, rs, curve);
      y.conservativeResize(n, m);
      y.row(n - 1) = curve;
      if (n < minimum) continue;
      const Eigen::RowVectorXd mean = y.colwise().mean();
      const Eigen::RowVectorXd sd = ((y.rowwise() - mean).array().square().colwise().sum() / (n - 1.0)).sqrt();
      const double c = m > 1 ? simultaneous_critical_value(y, level).value : student_t_quantile(level, n - 1.0);
      const double widest = c * sd.maxCoeff() / std::sqrt(static_cast<double>(n));
      met = widest <= half_width;
      if (met || n == maximum) {
        covers = true;
        for (int j = 0; j < m; ++j) {
          const double x = m > 1 ? static_cast<double>(j) / (m - 1) : 0.0;
          if (std::abs(mean(j) - true_mean(x)) > c * sd(j) / std::sqrt(static_cast<double>(n))) covers = false;
        }
        total_n += n;
        break;
      }
    }
    if (covers) ++covered;
    if (!met) ++exhausted;
  }
  out.coverage = static_cast<double>(covered) / replications;
  out.mean_n = static_cast<double>(total_n) / replications;
  out.exhausted = static_cast<double>(exhausted) / replications;
  return out;
}

StoppingCoverage growth_coverage(const CoverageModel& model, int pilot, int maximum, double half_width,
                                 int replications, double level, std::uint64_t seed) {
  StoppingCoverage out;
  out.replications = replications;
  CoverageModel scalar = model;
  scalar.points = 1;
  Eigen::RowVectorXd curve(1);
  long covered = 0, exhausted = 0, total_n = 0;
  std::vector<double> y;
  for (int rep = 0; rep < replications; ++rep) {
    RandomStream rs(seed, 4u + (model.skewed ? 1u : 0u), static_cast<std::uint32_t>(rep), StreamId::other);
    y.clear();
    auto draw = [&] {
      draw_curve(scalar, rs, curve);
      y.push_back(curve(0));
    };
    auto mean_sd = [&](double& mean, double& sd) {
      const double n = static_cast<double>(y.size());
      mean = 0.0;
      for (double v : y) mean += v / n;
      double ss = 0.0;
      for (double v : y) ss += (v - mean) * (v - mean);
      sd = std::sqrt(ss / (n - 1.0));
    };
    for (int i = 0; i < pilot; ++i) draw();
    double mean = 0.0, sd = 0.0;
    mean_sd(mean, sd);
    int n = pilot;  // the plan: the smallest N with t_{N-1} s / sqrt(N) <= h
    while (n < maximum && student_t_quantile(level, n - 1.0) * sd / std::sqrt(static_cast<double>(n)) > half_width) ++n;
    if (student_t_quantile(level, n - 1.0) * sd / std::sqrt(static_cast<double>(n)) > half_width) ++exhausted;
    while (static_cast<int>(y.size()) < n) draw();
    mean_sd(mean, sd);
    const double h = student_t_quantile(level, n - 1.0) * sd / std::sqrt(static_cast<double>(n));
    if (std::abs(mean - true_mean(0.0)) <= h) ++covered;
    total_n += n;
  }
  out.coverage = static_cast<double>(covered) / replications;
  out.mean_n = static_cast<double>(total_n) / replications;
  out.exhausted = static_cast<double>(exhausted) / replications;
  return out;
}

double ConformalCoverage::standard_error() const {
  return replications > 0 ? std::sqrt(coverage * (1.0 - coverage) / replications) : 0.0;
}

ConformalCoverage conformal_coverage(const CoverageModel& model, int n, int replications, double level,
                                     std::uint64_t seed) {
  ConformalCoverage out;
  out.replications = replications;
  const int m = model.points;
  const int calibrate = n / 2, train = n - calibrate;
  out.calibration = static_cast<std::size_t>(calibrate);
  const auto k = static_cast<std::size_t>(std::ceil((calibrate + 1.0) * level - 1e-9));
  out.defined = k <= out.calibration;
  out.exact = static_cast<double>(k) / (calibrate + 1.0);
  out.upper_bound = level + 1.0 / (calibrate + 1.0);
  if (!out.defined) return out;
  Eigen::MatrixXd all(n, m), t(train, m), c(calibrate, m);
  Eigen::RowVectorXd fresh(m), curve(m);
  long covered = 0;
  for (int rep = 0; rep < replications; ++rep) {
    RandomStream rs(seed, 6u + (model.skewed ? 1u : 0u), static_cast<std::uint32_t>(rep), StreamId::other);
    for (int i = 0; i < n; ++i) {
      draw_curve(model, rs, curve);
      all.row(i) = curve;
      (i % 2 == 0 ? t.row(i / 2) : c.row(i / 2)) = curve;  // replicate i: even trains, odd calibrates
    }
    draw_curve(model, rs, fresh);
    const ConformalBand b = conformal_band(t, c, level);
    bool holds = true;
    for (int j = 0; j < m; ++j) {
      holds = holds && b.lower[j] <= fresh(j) && fresh(j) <= b.upper[j];
      out.mean_half_width += 0.5 * (b.upper[j] - b.lower[j]) / (static_cast<double>(replications) * m);
    }
    covered += holds;
    const Eigen::RowVectorXd mean = all.colwise().mean();
    const Eigen::RowVectorXd sd = ((all.rowwise() - mean).array().square().colwise().sum() / (n - 1.0)).sqrt();
    const double tq = student_t_quantile(level, n - 1.0) * std::sqrt(1.0 + 1.0 / n);
    out.mean_prediction_half_width += tq * sd.mean() / replications;
  }
  out.coverage = static_cast<double>(covered) / replications;
  return out;
}

}  // namespace sdem
