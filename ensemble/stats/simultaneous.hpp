#pragma once
/// Critical values of simultaneous confidence bands for the mean curve of n replicate curves on
/// a grid of m points (docs/STATISTICS.md). The band is mean_j +- c s_j / sqrt(n) with one c for
/// the whole grid, chosen so that the band covers the whole true mean curve with the confidence
/// level:
///  - "pointwise-t": one grid point, c = t_{n-1}(1 - alpha/2) (nothing to make simultaneous);
///  - "euler-t": the expected-Euler-characteristic (Rice upcrossing) bound of the studentised
///    t-field (Worsley 1994; Adler & Taylor 2007), its length (Lipschitz-Killing curvature L1)
///    estimated from the normalised residuals (Taylor & Worsley 2007), where that gives a
///    smaller c than Bonferroni (n >= 3: with two replicates L1 is not estimable);
///  - "bonferroni-t": c = t_{n-1}(1 - alpha/(2m)), the conservative floor (always valid).
/// Always t_{n-1}(1 - alpha/2) <= c <= t_{n-1}(1 - alpha/(2m)).
#include <Eigen/Core>

#include <string>

namespace sdem {

struct CriticalValue {
  std::string method;       ///< "pointwise-t", "euler-t" or "bonferroni-t"
  double value = 0.0;       ///< c [-]
  double pointwise = 0.0;   ///< t_{n-1}(1 - alpha/2)
  double bonferroni = 0.0;  ///< t_{n-1}(1 - alpha/(2m))
  double length = 0.0;      ///< estimated L1 of the normalised process along the grid [-]
  int points = 0;           ///< m: grid points with a non-zero spread
  int replicates = 0;       ///< n
};

/// The Euler-characteristic (Rice) bound of P(max_j |T_j| >= c) for a t-field with `dof` degrees
/// of freedom and length L1: 2 [P(t_dof >= c) + L1 / (2 pi) (1 + c^2/dof)^(-(dof - 1)/2)].
double euler_t_exceedance(double c, double dof, double length);

/// Curves: n x m, replicate i in row i, grid points in column order (along x). Columns with
/// zero spread (all replicates equal up to rounding) must be left out by the caller. n >= 2.
CriticalValue simultaneous_critical_value(const Eigen::MatrixXd& curves, double level);

/// The critical value at `n` replicates for a process of known length L1 over m points (what
/// `sdem plan` extrapolates with): the same rule as simultaneous_critical_value.
CriticalValue simultaneous_critical_value(int n, int m, double length, double level);

/// L1 estimate of the normalised residual process (Taylor & Worsley 2007): the length of the
/// path of the unit residual vectors u_j = r_j / |r_j| on the sphere, sum of arc lengths
/// 2 asin(|u_{j+1} - u_j| / 2).
double residual_length(const Eigen::MatrixXd& curves);

/// True when the values' spread is at rounding level: |values - mean| <= 64 eps (|mean| + tiny).
bool zero_spread(const double* values, std::size_t n, std::size_t stride = 1);

}  // namespace sdem
