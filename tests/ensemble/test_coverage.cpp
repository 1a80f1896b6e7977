// Coverage of the bands against the truth of synthetic curves with a known mean (a random offset
// plus a smooth random wiggle along x; and a skewed offset): the simultaneous band covers the
// whole mean curve at least 95 % of the time (less 3 standard errors of the 1,000-replication
// estimate) and, where it is not the Bonferroni floor, at most 99.5 % (it is not uselessly
// wide); the pointwise mean band covers a point 95 % of the time and the prediction band a new
// specimen. Independent reference: the known mean and fresh draws.
#include "ensemble/stats/coverage.hpp"
#include "ensemble/stats/simultaneous.hpp"

#include <catch2/catch.hpp>

#include <boost/math/distributions/students_t.hpp>

#include <Eigen/QR>

#include <cmath>

using namespace sdem;

TEST_CASE("Simultaneous, pointwise and prediction bands cover as stated at every n", "[stats][coverage]") {
  const int replications = 1000;
  for (bool skewed : {false, true}) {
    for (int n : {2, 3, 5, 10, 30}) {
      CoverageModel model;
      model.skewed = skewed;
      CoverageResult r = coverage(model, n, replications, 0.95, 7);
      INFO("skewed " << skewed << ", n " << n << ": simultaneous " << r.simultaneous << ", pointwise " << r.pointwise
                     << ", prediction " << r.prediction << ", euler-t in " << r.methods["euler-t"] << " replications");
      CHECK(r.simultaneous >= 0.95 - 3.0 * r.standard_error(0.95));
      if (r.methods["bonferroni-t"] == 0) CHECK(r.simultaneous <= 0.995);
      // Pointwise shares average 41 correlated points: allow 3 standard errors of one point.
      const double tolerance = 3.0 * r.standard_error(0.95) + (skewed ? 0.01 : 0.0);
      CHECK(r.pointwise == Approx(0.95).margin(tolerance));
      CHECK(r.prediction == Approx(0.95).margin(tolerance));
      CHECK(r.mean_critical <= r.mean_bonferroni + 1e-12);
      if (n == 2) CHECK(r.methods["bonferroni-t"] == replications);
      if (n >= 10) CHECK(r.methods["euler-t"] == replications);
    }
  }
}

TEST_CASE("Simultaneous critical values lie between the pointwise and the Bonferroni t quantiles", "[stats]") {
  for (int n : {2, 3, 4, 7, 20, 1000}) {
    const boost::math::students_t_distribution<double> t(n - 1.0);
    for (int m : {1, 2, 10, 100}) {
      for (double length : {0.0, 0.5, 3.0, 30.0, 1e4}) {
        const CriticalValue c = simultaneous_critical_value(n, m, length, 0.95);
        const double pointwise = boost::math::quantile(t, 0.975);
        const double bonferroni = boost::math::quantile(t, 1.0 - 0.025 / m);
        CHECK(c.pointwise == Approx(pointwise).epsilon(1e-12));
        CHECK(c.bonferroni == Approx(bonferroni).epsilon(1e-12));
        CHECK(c.value >= pointwise * (1 - 1e-12));
        CHECK(c.value <= bonferroni * (1 + 1e-12));
        if (m == 1) CHECK(c.method == "pointwise-t");
        if (c.method == "euler-t") CHECK(euler_t_exceedance(c.value, n - 1.0, length) == Approx(0.05).epsilon(1e-6));
      }
    }
  }
}

TEST_CASE("Euler-characteristic bound: Gaussian limit and the exact upcrossing rate of a cosine process", "[stats]") {
  // For dof -> infinity the t-field density tends to the Gaussian one, exp(-c^2/2) / (2 pi).
  const double c = 3.0, length = 2.0;
  const double gauss = 2.0 * (0.5 * std::erfc(c / std::sqrt(2.0)) + length / (2.0 * M_PI) * std::exp(-0.5 * c * c));
  CHECK(euler_t_exceedance(c, 1e7, length) == Approx(gauss).epsilon(1e-5));
  // L1 of the residual path: curves a_i cos(w x) + b_i sin(w x) have unit residual vectors that
  // turn at the rate w (the normalised process has derivative variance w^2), so L1 = w (x1 - x0).
  Eigen::MatrixXd y(4, 201);
  const double a[4] = {1.0, -0.3, 0.2, -0.9}, b[4] = {0.4, 1.1, -0.8, -0.7};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 201; ++j) y(i, j) = a[i] * std::cos(2.0 * j / 200.0) + b[i] * std::sin(2.0 * j / 200.0);
  // Centred residuals of (a, b) span a plane: the unit vectors move along a great circle only
  // when the centred a and b columns are orthonormal; in general the path is an ellipse mapped
  // to the sphere, whose length lies between w times the smallest and largest axis ratio; a
  // whitened check: for orthonormal centred (a, b) the length is exactly 2.
  Eigen::MatrixXd ab(4, 2);
  for (int i = 0; i < 4; ++i) ab(i, 0) = a[i], ab(i, 1) = b[i];
  ab = ab.rowwise() - ab.colwise().mean();
  Eigen::MatrixXd q = Eigen::MatrixXd(ab.householderQr().householderQ()).leftCols(2);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 201; ++j) y(i, j) = q(i, 0) * std::cos(2.0 * j / 200.0) + q(i, 1) * std::sin(2.0 * j / 200.0);
  CHECK(residual_length(y) == Approx(2.0).epsilon(1e-4));
}

TEST_CASE("Zero spread is rounding-level spread", "[stats]") {
  const double same[3] = {0.3, 0.3, 0.3};
  const double rounded[3] = {0.1 + 0.2, 0.3, 0.3};
  const double real[3] = {0.3, 0.3000001, 0.3};
  CHECK(zero_spread(same, 3));
  CHECK(zero_spread(rounded, 3));
  CHECK_FALSE(zero_spread(real, 3));
}
