// The gw-solver table and its interpolant: against direct solves between the nodes, continuous
// and non-decreasing everywhere (by construction, checked here densely), its own derivative,
// independent of the thread count, and its reader's messages.
#include "engine//contact/rough_gw.hpp"
#include "engine/core/error.hpp"
#include "engine/core/simd.hpp"
#include "engine/gw/table.hpp"
#include "tests/paper_tables.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>

using namespace sdem;
using namespace sdem::gw;

TEST_CASE("The shipped table covers mu in [0.5, 100] and records its command", "[gw][table]") {
  const Table& t = default_table();
  CHECK(t.mu_min() == 0.5);
  CHECK(t.mu_max() == 100.0);
  CHECK(t.command().rfind("sdem gw-table ", 0) == 0);
  CHECK(t.nodes() == 401 + 99);
  CHECK(Table::parse(t.text(), "round trip").text() == t.text());
}

TEST_CASE("The interpolant matches direct solves between the nodes", "[gw][table]") {
  // Random points off the nodes (fixed seed): alpha' in (-2.5, 1), case I alpha in (0.01, 1)
  // and beyond the last node, mu log-uniform in the table's range. The solver runs at the
  // table's own grid, so the difference is the interpolation error alone: geometric in mu with
  // 33 nodes (step 0.166 in ln mu), then cubic in alpha'.
  const Table& t = default_table();
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int i = 0; i < 60; ++i) {
    const double mu = std::exp(std::log(0.5) + u(rng) * std::log(200.0));
    const double ap =
        i % 3 == 0 ? -2.5 + 3.5 * u(rng) : (i % 3 == 1 ? 1.0 / (0.01 + 0.99 * u(rng)) : 100.0 + 900.0 * u(rng));
    double direct = solve(Model::modified, mu, ap).force_sigma;
    // The continuity correction at -3 sigma, f(-3) (alpha'/-3)^16, is part of the law.
    if (ap < 0.0) direct -= solve(Model::modified, mu, -3.0).force_sigma * std::pow(ap / -3.0, 16);
    const double table = t.evaluate(ap, mu).force;
    INFO("mu " << mu << ", alpha' " << ap << ": table " << table << ", solver " << direct);
    CHECK(table == Approx(direct).epsilon(1e-3));
    worst = std::max(worst, std::abs(table / direct - 1.0));
  }
  INFO("largest relative difference " << worst);
  CHECK(worst > 0.0);
}

TEST_CASE("The interpolant is continuous, non-decreasing and zero at a gap of 3 sigma", "[gw][table]") {
  const Table& t = default_table();
  for (double mu : {0.5, 0.73, 3.3, 10.0, 49.0, 100.0}) {
    INFO("mu " << mu);
    const Table::Curve b = t.curve(mu);
    double previous = 0.0, ap = -3.0;
    double worst_jump = 0.0;
    while (ap < 1500.0) {
      const double step = ap < 2.0 ? 1e-4 : 1e-4 * ap;
      const Table::Value v = t.evaluate(ap, b);
      CHECK(v.force >= previous);
      CHECK(v.slope >= 0.0);
      // Continuity: the rise over a step is bounded by the slope (no jump at any node, at
      // alpha' = 1, at the last case I node or at the continuity correction).
      const double next = t.evaluate(ap + step, b).force;
      worst_jump =
          std::max(worst_jump, (next - v.force) - 2.0 * step * std::max(v.slope, t.evaluate(ap + step, b).slope));
      previous = v.force;
      ap += step;
      if (v.force < previous) break;
    }
    CHECK(worst_jump <= 1e-9);
    CHECK(t.evaluate(-3.0, b).force == 0.0);
    CHECK(t.evaluate(-3.0 + 1e-6, b).force < 1e-6 * t.evaluate(0.0, b).force);
    CHECK(t.evaluate(-4.0, b).force == 0.0);
  }
}

TEST_CASE("A precomputed curve gives the bits of the on-the-fly interpolation", "[gw][table]") {
  const Table& t = default_table();
  for (double mu : {0.5, 0.61, 9.9, 100.0}) {
    const Table::Curve c = t.curve(mu);
    for (double ap = -3.1; ap < 300.0; ap += ap < 2.0 ? 0.0173 : 1.37) {
      INFO("mu " << mu << ", alpha' " << ap);
      CHECK(t.evaluate(ap, c).force == t.evaluate(ap, mu).force);
      CHECK(t.evaluate(ap, c).slope == t.evaluate(ap, mu).slope);
    }
  }
}

TEST_CASE("The law's vector path gives the scalar path's bits with gw-solver", "[gw][table][contact]") {
  // The force loop evaluates four contacts at a time; a contact must get the same force whichever
  // lane or path it lands in (results must not depend on the thread count).
  const RoughGwNormal law = test::rough_law(13.0, RoughCoefficients::gw_solver);
  const double reff = 4e-3, estar = 3e9;
  for (double sigma : {1e-6, 3.3e-5}) {
    for (double base = -3.3; base < 40.0; base += 0.37) {
      NormalKinematicsT<simd::Real> k{};
      for (int i = 0; i < simd::kLanes; ++i) {
        const double ap = base * (1.0 + 0.9 * i);
        k.overlap[i] = ap * sigma;
        k.effective_radius[i] = reff;
        k.effective_modulus[i] = estar;
        k.half_compliance[i] = 0.5 / estar;
        k.roughness[i] = sigma;
        const auto terms = RoughGwNormal::pair_terms(PairGeometry{sigma, reff, estar});
        k.terms[0][i] = terms[0];
        k.terms[1][i] = terms[1];
      }
      k.all_rough = true;
      const NormalResultT<simd::Real> v = law.evaluate(k);
      for (int i = 0; i < simd::kLanes; ++i) {
        INFO("alpha' " << k.overlap[i] / sigma);
        const NormalResult s = law.evaluate(test::rough_contact(k.overlap[i], reff, estar, sigma));
        CHECK(v.force[i] == s.force);
        CHECK(v.stiffness[i] == s.stiffness);
        CHECK(v.regime[i] == s.regime);
      }
    }
  }
}

TEST_CASE("The interpolant's slope is the derivative of its force", "[gw][table]") {
  const Table& t = default_table();
  for (double mu : {0.8, 12.0, 77.0})
    for (double ap : {-2.7, -1.234, -0.01, 0.37, 0.999, 1.5, 7.3, 150.0, 2000.0}) {
      INFO("mu " << mu << ", alpha' " << ap);
      const double e = 1e-6 * std::max(1.0, ap);
      const double d = (t.evaluate(ap + e, mu).force - t.evaluate(ap - e, mu).force) / (2 * e);
      CHECK(t.evaluate(ap, mu).slope == Approx(d).epsilon(1e-5));
    }
}

TEST_CASE("A computed table does not depend on the thread count", "[gw][table]") {
  TableGrid g;
  g.mu_min = 2.0;
  g.mu_max = 20.0;
  g.mu_points = 4;
  g.points = 21;
  g.case1_points = 5;
  SolverOptions o;
  o.cells = 32;
  const Table one = Table::compute(g, o, "test", 1), two = Table::compute(g, o, "test", 2);
  CHECK(one.text() == two.text());
  // Each node is the solver's value at that node.
  CHECK(one.node_force(1, 7) == solve(Model::modified, one.mu_nodes()[1], one.node_alpha_prime(7), o).force_sigma);
  CHECK(one.node_alpha_prime(20) == 1.0);
  CHECK(one.node_alpha_prime(21) == Approx(5.0 / 4.0));
}

TEST_CASE("The table reader names the line and the fix", "[gw][table][input]") {
  const std::string head = "# command: x\nmu,alpha_prime,normalisation,p_star\n";
  const std::string good = head +
                           "1,-3,sigma,0.001\n1,-1,sigma,0.1\n1,1,sigma,1.6\n1,2,delta,1.3\n"
                           "2,-3,sigma,0.002\n2,-1,sigma,0.2\n2,1,sigma,1.9\n2,2,delta,1.6\n";
  const Table t = Table::parse(good, "t.csv");
  CHECK(t.nodes() == 4);
  CHECK(t.evaluate(2.0, 1.0).force == Approx(1.3 * std::pow(2.0, 1.5)).epsilon(1e-12));
  CHECK_THROWS_MATCHES(Table::parse("mu,alpha,p\n", "t.csv"), InputError,
                       Catch::Message("t.csv:1: expected the header mu,alpha_prime,normalisation,p_star (got "
                                      "'mu,alpha,p'); write tables with sdem gw-table"));
  std::string falling = good;
  falling.replace(falling.find("1,-1,sigma,0.1"), 14, "1,-1,sigma,0.0");
  CHECK_THROWS_MATCHES(Table::parse(falling, "t.csv"), InputError,
                       Catch::Message("t.csv:4: p_star: the force must not fall as alpha' grows (0 after 0.001 in "
                                      "units of P_H(sigma))"));
  std::string off_grid = good;
  off_grid.replace(off_grid.find("2,-1,sigma"), 10, "2,-0.9,sigma");
  CHECK_THROWS_MATCHES(Table::parse(off_grid, "t.csv"), InputError,
                       Catch::Message("t.csv:8: alpha_prime: the grid has -1 here (got -0.9)"));
  std::string wrong_norm = good;
  wrong_norm.replace(wrong_norm.find("1,2,delta"), 9, "1,2,sigma");
  CHECK_THROWS_MATCHES(Table::parse(wrong_norm, "t.csv"), InputError,
                       Catch::Message("t.csv:6: normalisation: eq. 43 uses delta at alpha' = 2"));
  CHECK_THROWS_WITH(Table::parse(head + "1,-3,sigma,abc\n", "t.csv"), "t.csv:3: p_star: not a number ('abc')");
}

TEST_CASE("The three coefficient sources of rough-gw agree where the paper is consistent", "[gw][table][contact]") {
  // gw-solver against the paper's Tables 1-3 (the table source) as the law evaluates them. At
  // the nodes the model and the tables agree within 0.5 % (test_gw_solver), except at alpha' = 0
  // (3.4-3.8 %, docs/PHYSICS.md); the polynomials pass through that low node, so between -3/4
  // and 1/2 they sit up to about 4 % below the model. Where the force is small (alpha' < -2)
  // the tables are noise of about 0.005 P_H(sigma).
  const double sigma = 1e-5, reff = 5e-3, estar = 1e9;
  const double ph_sigma = 4.0 / 3.0 * estar * std::sqrt(reff) * std::pow(sigma, 1.5);
  for (const auto& row : sdem::test::kPaper) {
    const RoughGwNormal paper = test::rough_law(row.mu), solver = test::rough_law(row.mu, RoughCoefficients::gw_solver);
    for (double ap = -2.0; ap <= 6.0; ap += 0.05) {
      const NormalKinematics k = test::rough_contact(ap * sigma, reff, estar, sigma);
      const double a = paper.evaluate(k).force / ph_sigma, b = solver.evaluate(k).force / ph_sigma;
      INFO("mu " << row.mu << ", alpha' " << ap << ": table " << a << ", gw-solver " << b);
      CHECK(std::abs(a - b) <= std::max(0.045 * b, 0.006));
      CHECK(paper.evaluate(k).regime == solver.evaluate(k).regime);
    }
  }
  // A smooth pair is Hertz, bit for bit, with every source.
  const RoughGwNormal solver = test::rough_law(3.0, RoughCoefficients::gw_solver);
  const NormalKinematics k = test::rough_contact(2e-5, reff, estar, 0.0);
  CHECK(solver.evaluate(k).force == 4.0 / 3.0 * estar * std::sqrt(reff * 2e-5) * 2e-5);
  CHECK_THROWS_WITH(test::rough_law(150.0, RoughCoefficients::gw_solver),
                    Catch::StartsWith("contact/mu: must be in [0.5, 100] for the gw-solver coefficients (got 150)"));
}
