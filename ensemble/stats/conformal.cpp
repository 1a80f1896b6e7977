#include "ensemble/stats/conformal.hpp"

#include "ensemble/stats/simultaneous.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sdem {

std::size_t conformal_min_calibration(double level) {
  // The smallest m with ceil((m + 1) level) <= m, i.e. m >= level / (1 - level); the 1e-9 keeps
  // 0.95 / 0.05 = 19 from rounding to 19.000000000000004.
  return static_cast<std::size_t>(std::ceil(level / (1.0 - level) - 1e-9));
}

ConformalBand conformal_band(const Eigen::MatrixXd& training, const Eigen::MatrixXd& calibration, double level) {
  ConformalBand b;
  b.training = static_cast<std::size_t>(training.rows());
  b.calibration = static_cast<std::size_t>(calibration.rows());
  const Eigen::Index points = training.cols();
  if (b.training < 2 || points == 0) return b;
  b.centre.resize(points);
  b.modulation.resize(points);
  double smallest = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < points; ++j) {
    const Eigen::VectorXd col = training.col(j);
    const double mean = col.mean();
    b.centre[j] = mean;
    const bool flat = zero_spread(col.data(), static_cast<std::size_t>(col.size()));
    b.modulation[j] = flat ? 0.0 : std::sqrt((col.array() - mean).square().sum() / (col.size() - 1.0));
    if (b.modulation[j] > 0.0) smallest = std::min(smallest, b.modulation[j]);
  }
  for (double& s : b.modulation)
    if (!(s > 0.0)) s = std::isfinite(smallest) ? smallest : 1.0;
  const std::size_t m = b.calibration;
  const auto k = static_cast<std::size_t>(std::ceil((m + 1.0) * level - 1e-9));
  b.rank = k;
  if (k > m || k == 0) return b;
  std::vector<double> scores;
  for (Eigen::Index i = 0; i < calibration.rows(); ++i) {
    double r = 0.0;
    for (Eigen::Index j = 0; j < points; ++j)
      r = std::max(r, std::abs(calibration(i, j) - b.centre[j]) / b.modulation[j]);
    scores.push_back(r);
  }
  std::nth_element(scores.begin(), scores.begin() + static_cast<std::ptrdiff_t>(k - 1), scores.end());
  b.radius = scores[k - 1];
  b.lower.resize(points);
  b.upper.resize(points);
  for (Eigen::Index j = 0; j < points; ++j) {
    b.lower[j] = b.centre[j] - b.radius * b.modulation[j];
    b.upper[j] = b.centre[j] + b.radius * b.modulation[j];
  }
  b.defined = true;
  return b;
}

}  // namespace sdem
