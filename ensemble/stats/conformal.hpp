#pragma once
/// A split-conformal prediction band for a new specimen's whole curve (docs/STATISTICS.md,
/// "Conformal band"; Lei, G'Sell, Rinaldo, Tibshirani & Wasserman 2018; for functional data
/// Diquigiovanni, Fontana & Vantini 2021). The curves are split in two: the training curves give
/// a centre mu(x) (their mean) and a modulation s(x) (their sd); each calibration curve i scores
/// R_i = max_x |y_i(x) - mu(x)| / s(x); with m calibration curves and k = ceil((m + 1)(1 - alpha)),
/// the band mu(x) +- R_(k) s(x) holds a new exchangeable curve entirely with probability at least
/// 1 - alpha, and at most 1 - alpha + 1 / (m + 1) when the scores have no ties. It is finite only
/// when k <= m, i.e. m >= 1 / alpha - 1 (19 at 95 %, 9 at 90 %).
#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

namespace sdem {

struct ConformalBand {
  bool defined = false;
  std::size_t training = 0, calibration = 0;
  std::size_t rank = 0;  ///< k, the rank of the score that is the band's radius (1-based)
  double radius = 0.0;   ///< R_(k)
  std::vector<double> centre, modulation, lower, upper;
};

/// The fewest calibration curves that give a finite band at `level`.
std::size_t conformal_min_calibration(double level);

/// The band from training curves (rows; at least 2) and calibration curves (rows), on the same
/// points (columns). Where every training curve has the same value the modulation is the smallest
/// positive one of the other points (1 where there is none): a rule of the training curves alone,
/// so the band's guarantee holds.
ConformalBand conformal_band(const Eigen::MatrixXd& training, const Eigen::MatrixXd& calibration, double level);

}  // namespace sdem
