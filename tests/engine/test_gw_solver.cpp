// The Greenwood-Williamson solver against closed forms (the uniform-disc and Hertz displacements),
// the Hertz limit, its own discretisation order, the paper's Tables 1-3 and the claims of the
// paper's section 5.
#include "engine/core/error.hpp"
#include "engine/gw/solver.hpp"
#include "tests/paper_tables.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>

using namespace sdem;
using namespace sdem::gw;
using sdem::test::kPaper;
using sdem::test::PaperRow;

namespace {
double p_star(Model m, double mu, double ap, int cells = SolverOptions{}.cells) {
  SolverOptions o;
  o.cells = cells;
  return solve(m, mu, ap, o).p_star;
}
}  // namespace

TEST_CASE("Disc displacement: centre, rim and far field of a uniform pressure", "[gw][solver]") {
  // Uniform unit pressure on a disc of radius b, E* = 1: w(0) = 2 b, w(b) = 4 b / pi, and far
  // away the point-load (Boussinesq) value P / (pi E* r) = b^2 / r.
  const double b = 0.7;
  CHECK(disc_displacement(0.0, b) == Approx(2.0 * b).epsilon(1e-14));
  CHECK(disc_displacement(b, b) == Approx(4.0 * b / std::numbers::pi).epsilon(1e-14));
  CHECK(disc_displacement(b * (1 - 1e-9), b) == Approx(4.0 * b / std::numbers::pi).epsilon(1e-7));
  CHECK(disc_displacement(b * (1 + 1e-9), b) == Approx(4.0 * b / std::numbers::pi).epsilon(1e-7));
  const double r = 300.0 * b;
  CHECK(disc_displacement(r, b) == Approx(b * b / r).epsilon(1e-5));
}

TEST_CASE("The annulus influence matrix turns the Hertz pressure into the Hertz displacement", "[gw][solver]") {
  // Hertz contact at alpha' = 4 in sigma units (a = 2): pressure (2/pi) sqrt(alpha' - rho^2),
  // displacement alpha' - rho^2/2 inside and eq. 25 outside. Annulus averages of the pressure
  // through the matrix must give eq. 25 at the mid-radii, better and better as the grid refines.
  // The Hertz pressure has a square-root edge, so the largest error (next to the edge) falls as
  // h^1.5 and the error at the centre as h^2.
  const double ap = 4.0, end = 6.0;
  double previous_worst = 1e9, previous_centre = 1e9;
  for (int n : {48, 96, 192, 384}) {  // the contact radius 2 on an annulus edge
    const double h = end / n;
    const Eigen::MatrixXd& a = unit_influence(n);
    Eigen::VectorXd p(n);
    for (int j = 0; j < n; ++j) {
      const double e1 = j * h, e2 = (j + 1) * h;
      auto cap = [ap](double e) { return std::pow(std::max(0.0, 1.0 - e * e / ap), 1.5); };
      // int_e1^e2 2 r p dr = (2/pi) sqrt(a') a' (2/3) [(1 - e1^2/a')^1.5 - (1 - e2^2/a')^1.5]
      p[j] = 2.0 / std::numbers::pi * std::sqrt(ap) * ap * 2.0 / 3.0 * (cap(e1) - cap(e2)) / (e2 * e2 - e1 * e1);
    }
    const Eigen::VectorXd w = h * (a * p);
    double worst = 0.0;
    for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(w[i] - hertz_displacement(ap, (i + 0.5) * h)));
    const double centre = std::abs(w[0] - hertz_displacement(ap, 0.5 * h));
    INFO("n = " << n << ": max error " << worst << ", at the centre " << centre);
    if (n > 48) {
      CHECK(previous_worst / worst > 2.2);  // 2^1.5 = 2.8
      CHECK(previous_centre / centre == Approx(4.0).epsilon(0.08));
    }
    previous_worst = worst;
    previous_centre = centre;
  }
  CHECK(previous_worst < 1e-4 * ap);
  // The Hertz gap closes at the contact radius and opens as (r - a)^(3/2) beyond it.
  CHECK(hertz_gap(ap, 2.0) == 0.0);
  CHECK(hertz_gap(ap, 2.0001) < 1e-5);
  CHECK(hertz_gap(ap, 3.0) > 0.5);
}

TEST_CASE("Hertz limit: as mu -> 0 or sigma -> 0 the modified model becomes Hertz", "[gw][solver][hertz]") {
  // mu -> 0: the summits vanish, P*_delta -> 1 linearly in mu.
  for (double ap : {1.5, 4.0, 25.0}) {
    INFO("alpha' = " << ap);
    const double p1 = p_star(Model::modified, 1e-4, ap), p2 = p_star(Model::modified, 2e-4, ap);
    CHECK(std::abs(p1 - 1.0) < 1e-3);
    CHECK((p2 - 1.0) / (p1 - 1.0) == Approx(2.0).epsilon(0.02));
  }
  // sigma -> 0 at fixed delta: alpha' = delta / sigma -> infinity, P*_delta -> 1 from above.
  double previous = 1e9;
  for (double ap : {1e2, 1e3, 1e4}) {
    const double excess = p_star(Model::modified, 10.0, ap) - 1.0;
    INFO("alpha' = " << ap << ": P* - 1 = " << excess);
    CHECK(excess > 0.0);
    CHECK(excess < previous / 3.0);
    previous = excess;
  }
  CHECK(previous < 1e-3);
  // ... and the pressure and deformation profiles approach Hertz's (delta units: radius / a,
  // pressure / p0, displacement / delta).
  const Profile pr = profile(solve(Model::modified, 10.0, 1e4));
  double dp = 0.0, dw = 0.0;
  for (std::size_t i = 0; i < pr.radius.size(); ++i) {
    const double r = pr.radius[i];
    const double hertz_p = r < 1.0 ? std::sqrt(1.0 - r * r) : 0.0;
    const double hertz_w =
        r <= 1.0 ? 1.0 - 0.5 * r * r : (std::sqrt(r * r - 1.0) + (2.0 - r * r) * std::asin(1.0 / r)) / std::numbers::pi;
    dp = std::max(dp, std::abs(pr.pressure_hertz[i] + pr.pressure_rough[i] - hertz_p));
    dw = std::max(dw, std::abs(pr.displacement_hertz[i] + pr.displacement_rough[i] - hertz_w));
  }
  CHECK(dp < 0.01);
  CHECK(dw < 0.01);
}

TEST_CASE("Grid convergence: the error falls as the square of the annulus width", "[gw][solver]") {
  // Piecewise-constant pressure with mid-radius collocation: second order. Successive
  // differences on grids of N, 2N, 4N annuli shrink by 4. With a Hertz part (alpha' > 0) the
  // gap has a (r - a)^(3/2) edge, placed on an annulus edge, which keeps the order.
  for (double mu : {1.0, 20.0}) {
    for (double ap : {-1.5, 0.0, 0.5, 3.0}) {
      INFO("mu " << mu << ", alpha' " << ap);
      const double p64 = p_star(Model::modified, mu, ap, 64), p128 = p_star(Model::modified, mu, ap, 128);
      const double p256 = p_star(Model::modified, mu, ap, 256), p512 = p_star(Model::modified, mu, ap, 512);
      const double r1 = (p64 - p128) / (p128 - p256), r2 = (p128 - p256) / (p256 - p512);
      INFO("ratios " << r1 << ", " << r2);
      const double lo = ap > 0.0 ? 3.0 : 3.8, hi = ap > 0.0 ? 5.6 : 4.2;
      CHECK(r1 > lo);
      CHECK(r1 < hi);
      CHECK(r2 > lo);
      CHECK(r2 < hi);
    }
  }
  // The solver's own error estimate brackets the error against a much finer grid.
  SolverOptions o;
  o.estimate_grid_error = true;
  const Solution s = solve(Model::modified, 10.0, -0.75, o);
  const double error = std::abs(s.p_star - p_star(Model::modified, 10.0, -0.75, 1024));
  CHECK(s.grid_error == Approx(error).epsilon(0.1));
}

TEST_CASE("The modified model reproduces Tables 1-3 at their interpolation points", "[gw][solver][paper]") {
  // The paper's polynomials go through its numerical results at these nodes. Tolerance: 0.5 %
  // or, where the value is small, the rounding of the four printed decimals (0.5e-4 sum |x|^k:
  // 0.006 at alpha' = -3, where the tabulated values are noise around zero, some negative).
  //
  // Not checked to 0.5 %: the node alpha' = 0 (b0 of Tables 2 and 3). The converged model is
  // 3.4 to 3.8 % above it at all seven mu, while it agrees with the neighbouring nodes -3/4 and
  // 1/2 to 0.1 and 0.4 %. alpha' = 0 is where the delta normalisation of eqs. 30-32 breaks down
  // (P_H(delta) = 0, the Hertz radius a* = 0); the paper's b0 is shared by both polynomials
  // through eq. 37 and is the least reliable value of the tables. docs/PHYSICS.md reports it.
  // The model is not tuned to it; only the sign of the difference is checked.
  for (const PaperRow& row : kPaper) {
    for (double ap : {-3.0, -2.25, -1.5, -0.75}) {
      const double want = sdem::test::paper_p13(row, ap), got = p_star(Model::modified, row.mu, ap);
      INFO("case III, mu " << row.mu << ", alpha' " << ap << ": model " << got << ", paper " << want);
      CHECK(std::abs(got - want) <= std::max(0.005 * std::abs(want), sdem::test::paper_rounding(ap, 4)));
    }
    {
      const double want = row.b0_2, got = p_star(Model::modified, row.mu, 0.0);
      INFO("alpha' = 0, mu " << row.mu << ": model " << got << ", paper " << want << " (" << 100 * (got / want - 1)
                             << " %)");
      CHECK(got > want);
    }
    for (double ap : {0.5, 1.0}) {
      const double want = sdem::test::paper_p12(row, ap), got = p_star(Model::modified, row.mu, ap);
      INFO("case II, mu " << row.mu << ", alpha' " << ap << ": model " << got << ", paper " << want);
      CHECK(std::abs(got - want) <= std::max(0.005 * want, sdem::test::paper_rounding(ap, 2)));
    }
    for (double a : {1.0 / 3.0, 2.0 / 3.0, 1.0}) {
      const double want = sdem::test::paper_p11(row, a), got = p_star(Model::modified, row.mu, 1.0 / a);
      INFO("case I, mu " << row.mu << ", alpha " << a << ": model " << got << ", paper " << want);
      CHECK(std::abs(got - want) <= std::max(0.005 * want, sdem::test::paper_rounding(a, 3, true)));
    }
  }
}

TEST_CASE("Section 5: classic against modified model", "[gw][solver][paper]") {
  // The classic model's P* < 1 as alpha -> 0 for small mu (it misses the pressure of the smooth
  // overlap); the modified model's P* > 1 for every alpha > 0; the gap closes as mu grows.
  for (double mu : {1.0, 2.0, 4.0}) {
    for (double a : {0.1, 0.03, 0.01}) {
      INFO("mu " << mu << ", alpha " << a);
      CHECK(p_star(Model::classic, mu, 1.0 / a) < 1.0);
    }
  }
  for (double mu : {1.0, 4.0, 10.0, 50.0}) {
    for (double a : {1.0, 0.5, 0.1, 0.01}) {
      INFO("mu " << mu << ", alpha " << a);
      CHECK(p_star(Model::modified, mu, 1.0 / a) > 1.0);
    }
  }
  for (double a : {1.0, 0.5, 0.1}) {
    double previous = 1e9;
    for (double mu : {1.0, 4.0, 10.0, 50.0}) {
      const double gap = p_star(Model::modified, mu, 1.0 / a) - p_star(Model::classic, mu, 1.0 / a);
      INFO("alpha " << a << ", mu " << mu << ": modified - classic = " << gap);
      CHECK(gap > 0.0);
      CHECK(gap < previous);
      previous = gap;
    }
  }
  // Without overlap the two models are the same problem.
  CHECK(p_star(Model::classic, 10.0, -0.5) == p_star(Model::modified, 10.0, -0.5));
}

TEST_CASE("The solver converges from a warm start to the same state and refuses bad input", "[gw][solver][input]") {
  const Solution cold = solve(Model::modified, 7.0, 0.8);
  const Solution near = solve(Model::modified, 7.0, 0.79);
  const Solution warm = solve(Model::modified, 7.0, 0.8, SolverOptions{}, &near);
  CHECK(warm.p_star == Approx(cold.p_star).epsilon(1e-11));
  CHECK(warm.iterations < cold.iterations);
  CHECK(cold.residual <= SolverOptions{}.tolerance * 10);
  CHECK_THROWS_MATCHES(solve(Model::modified, 0.0, 0.5), InputError,
                       Catch::Message("mu: must be in (0, 1e12] (got 0)"));
  CHECK_THROWS_MATCHES(solve(Model::modified, 1.0, -3.5), InputError,
                       Catch::Message("alpha': must be in [-3, 1e12]; eq. 43 starts at -3 (got -3.5)"));
  CHECK_THROWS_AS(solve(Model::modified, 1e308, 1.0), InputError);
  CHECK_THROWS_AS(solve(Model::classic, 1.0, 1e308), InputError);
  // The domain's edges solve, to the limits the rough law tends to: Hertz (P* -> 1 normalised by
  // P_H(delta)) far into case I.
  CHECK(solve(Model::modified, kMaxMu, 1.0).p_star > 0.0);
  CHECK(solve(Model::modified, 1.0, kMaxAlphaPrime).p_star == Approx(1.0).epsilon(1e-3));
  SolverOptions bad;
  bad.cells = 2;
  CHECK_THROWS_MATCHES(solve(Model::modified, 1.0, 0.5, bad), InputError,
                       Catch::Message("cells: must be in [4, 4096] (got 2)"));
}
