// The rough-surface normal law (eq. 43, Tables 1-3) against the paper's tables, continuity,
// monotonicity, the Hertz limit, its own derivative, and in the engine.
#include "engine/contact/hertz.hpp"
#include "engine/contact/rough_gw.hpp"
#include "engine/core/error.hpp"
#include "engine/measure/measure.hpp"
#include "tests/paper_tables.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <memory>

using namespace sdem;
using namespace sdem::test;

namespace {

constexpr double kRRough = 0.0075, kERough = 2.747e9, kSigmaRough = 2e-5;

NormalResult law_at(const RoughPolynomials& p, double delta, double sigma = kSigmaRough) {
  return RoughGwNormal::evaluate_with(p, rough_contact(delta, kRRough, kERough, sigma));
}
double hertz(double x) { return 4.0 / 3.0 * kERough * std::sqrt(kRRough) * std::pow(x, 1.5); }

// Two spheres under the rough-gw law with the given coefficient source (dt 1e-7 s).
std::unique_ptr<Simulation> rough_pair_simulation(Particles p, const Material& m, const RoughGwParams& params) {
  ContactModel model;
  model.normal = RoughGwNormal(params);
  SimulationConfig c;
  c.time_step = 1e-7;
  return std::make_unique<Simulation>(std::move(p), Domain{}, std::vector<Material>{m}, model, c);
}

RoughGwNormal bound_law(RoughCoefficients source, double mu) { return rough_law(mu, source); }

}  // namespace

TEST_CASE("rough-gw reproduces Tables 1-3 at every mu and interpolation point", "[contact][rough]") {
  // Tolerances, from the continuity treatment (docs/PHYSICS.md):
  //  - case I: P11* + jump alpha^3 with |jump| = |P12*(1) - P11*(1)| <= 0.005: within 0.5 %;
  //  - case II: untouched: within 1e-12;
  //  - case III: the floor P13*(-3) is removed with weight (alpha'/-3)^16 and the dips are held
  //    flat: within 0.5 %, or 2e-4 absolute where |P13*| < 0.01 (values below the paper's own
  //    inconsistency |P13*(-3)| <= 0.0053); at alpha' = -3 the law gives exactly 0.
  for (const PaperRow& row : kPaper) {
    INFO("mu = " << row.mu);
    const RoughPolynomials p = rough_polynomials(row.mu, RoughCoefficients::table);
    for (double a : {0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0}) {
      // Case I through the law: P(delta) / P_H(delta) at delta = sigma / alpha.
      const double want = paper_p11(row, a);
      const double got = a == 0.0 ? p.case1(0.0) : law_at(p, kSigmaRough / a).force / hertz(kSigmaRough / a);
      CHECK(got == Approx(want).epsilon(0.005));
    }
    for (double a : {0.0, 0.5, 1.0}) {
      const double got = a == 1.0 ? p.case2(1.0) : law_at(p, a * kSigmaRough).force / hertz(kSigmaRough);
      CHECK(got == Approx(paper_p12(row, a)).epsilon(1e-12));
    }
    for (double a : {-2.25, -1.5, -0.75, 0.0}) {
      const double want = paper_p13(row, a);
      const double got = law_at(p, a * kSigmaRough).force / hertz(kSigmaRough);
      if (std::abs(want) < 0.01)
        CHECK(std::abs(got - want) < 2e-4);
      else
        CHECK(got == Approx(want).epsilon(0.005));
    }
    CHECK(law_at(p, -3.0 * kSigmaRough).force == 0.0);
    CHECK(std::abs(paper_p13(row, -3.0)) < 0.006);  // what the paper gives instead of 0
  }
}

TEST_CASE("rough-gw is continuous, non-negative and non-decreasing for mu in [1, 50]", "[contact][rough]") {
  const auto source = GENERATE(RoughCoefficients::table, RoughCoefficients::closed_form);
  for (double mu = 1.0; mu <= 50.0; mu *= 1.17) {
    INFO("mu = " << mu << ", source " << to_string(source));
    const RoughPolynomials p = rough_polynomials(mu, source);
    double prev = -1.0;
    const int n = 8000;
    for (int i = 0; i <= n; ++i) {
      const double delta = kSigmaRough * (-3.5 + 7.0 * i / n);
      const NormalResult r = law_at(p, delta);
      REQUIRE(r.force >= 0.0);
      REQUIRE(r.force >= prev);  // monotone on the grid
      prev = r.force;
    }
    // Continuity at the case boundaries: jumps vanish (relative to the local slope x 2 eps).
    for (double edge : {1.0, 0.0, -3.0}) {
      const double eps = 1e-9 * kSigmaRough;
      const double lo = law_at(p, edge * kSigmaRough - eps).force, hi = law_at(p, edge * kSigmaRough + eps).force;
      CHECK(std::abs(hi - lo) <= 1e-6 * hertz(kSigmaRough));
    }
    CHECK(law_at(p, -3.0 * kSigmaRough).force == 0.0);
    CHECK(law_at(p, -3.2 * kSigmaRough).force == 0.0);
    CHECK(law_at(p, -3.2 * kSigmaRough).regime == 0.0);
  }
}

TEST_CASE("rough-gw stiffness is the derivative of its force", "[contact][rough]") {
  for (double mu : {1.0, 4.0, 10.0, 50.0}) {
    const RoughPolynomials p = rough_polynomials(mu, RoughCoefficients::table);
    for (double a = -2.95; a < 4.0; a += 0.1) {
      if (std::abs(a - 1.0) < 0.02 || std::abs(a) < 0.02) continue;  // kinks between cases
      bool corner = false;
      for (int i = 0; i < 2; ++i) corner = corner || (a >= p.flat_from[i] - 0.02 && a <= p.flat_to[i] + 0.02);
      if (corner) continue;  // envelope corners
      const double h = 1e-6 * kSigmaRough, d = a * kSigmaRough;
      const double fd = (law_at(p, d + h).force - law_at(p, d - h).force) / (2.0 * h);
      INFO("mu " << mu << ", alpha' " << a);
      CHECK(law_at(p, d).stiffness == Approx(fd).epsilon(1e-5).margin(1e-9 * hertz(kSigmaRough) / kSigmaRough));
    }
  }
}

TEST_CASE("rough-gw with sigma = 0 is exactly Hertz, bit for bit", "[contact][rough][hertz]") {
  const RoughPolynomials p = rough_polynomials(10.0, RoughCoefficients::table);
  const HertzNormal h;
  for (double d = -1e-4; d < 1e-3; d += 1.3e-5) {
    const NormalKinematics k = rough_contact(d, kRRough, kERough, 0.0);
    const NormalResult a = RoughGwNormal::evaluate_with(p, k), b = h.evaluate(k);
    CHECK(a.force == b.force);
    CHECK(a.stiffness == b.stiffness);
    CHECK(a.contact_radius == b.contact_radius);
    CHECK(a.regime == b.regime);
  }
}

TEST_CASE("rough-gw closed-form source stays within a stated bound of the tables", "[contact][rough]") {
  // NOTES.md item 3: the closed forms miss single tabulated coefficients by up to 0.045; with up
  // to five coefficients per case and |alpha| <= 1 (|alpha'|^i weights on [-3, 0] are covered
  // by the smaller case III misfits), |P*_closed - P*_table| <= 5 x 0.045 = 0.225, plus the
  // closed forms' own case-I jump of up to 0.024: bound 0.25.
  for (double mu = 1.0; mu <= 50.0; mu *= 1.1) {
    const RoughPolynomials t = rough_polynomials(mu, RoughCoefficients::table);
    const RoughPolynomials c = rough_polynomials(mu, RoughCoefficients::closed_form);
    for (int i = 0; i <= 300; ++i) {
      const double a = i / 300.0;
      CHECK(std::abs(t.case1(a) - c.case1(a)) < 0.25);
      CHECK(std::abs(t.case2(a) - c.case2(a)) < 0.25);
      CHECK(std::abs(t.case3(-3.0 * a) - c.case3(-3.0 * a)) < 0.25);
    }
  }
  // NOTES.md item 1: the printed case III b3 (-0.2347/mu - 0.1473 ln mu + 0.226) makes
  // P13*(-3) "1.8 to 4.2" (1.79 at mu = 1); the refit lowers it by -27 x (printed - refit) and
  // leaves at most 0.5,
  // which the continuity treatment then removes.
  for (double mu : {1.0, 10.0, 50.0}) {
    const RoughPolynomials c = rough_polynomials(mu, RoughCoefficients::closed_form);
    const double printed_b3 = -0.2347 / mu - 0.1473 * std::log(mu) + 0.226;
    const double printed = c.raw_case3(-3.0) + (printed_b3 - c.e3) * -27.0;
    CHECK(printed > 1.75);
    CHECK(std::abs(c.raw_case3(-3.0)) < 0.5);
    CHECK(c.case3(-3.0) == Approx(0.0).margin(1e-15));
  }
}

TEST_CASE("rough-gw refuses mu outside [1, 50] and unknown sources", "[contact][rough][input]") {
  CHECK_THROWS_MATCHES(
      rough_polynomials(0.5, RoughCoefficients::table, "contact/mu"), InputError,
      Catch::Message("contact/mu: mu = 0.5 is outside [1, 50], the range of the "
                     "paper's table coefficients; sdem does not extrapolate them (choose mu in [1, 50], "
                     "or the gw-solver source)"));
  CHECK_THROWS_WITH(rough_polynomials(60.0, RoughCoefficients::closed_form),
                    Catch::Contains("mu = 60 is outside [1, 50]"));
  CHECK_THROWS_MATCHES(
      parse_rough_coefficients("tables", "--coefficients"), InputError,
      Catch::Message("--coefficients: unknown coefficient source 'tables'; use table, closed-form or gw-solver"));
  Particles p;
  p.add(0, Vec3::Zero(), 0.01, 2500.0, 0, -1e-5);
  ContactModel model;
  model.normal = RoughGwNormal{};
  CHECK_THROWS_MATCHES(Simulation(p, Domain{}, {test::elastic_material()}, model, SimulationConfig{}), InputError,
                       Catch::Message("particle 0: roughness must be >= 0 m (got -1e-05)"));
  RoughGwParams bad;
  bad.mu = 70.0;
  CHECK_THROWS_WITH(RoughGwNormal(bad),
                    Catch::StartsWith("contact/mu: must be in [1, 50] for the table coefficients (got 70)"));
  bad.coefficients = RoughCoefficients::gw_solver;  // [0.5, 100]
  CHECK_NOTHROW(RoughGwNormal(bad));
  bad.mu = 150.0;
  CHECK_THROWS_WITH(RoughGwNormal(bad, "/contact"),
                    Catch::StartsWith("/contact/mu: must be in [0.5, 100] for the gw-solver coefficients (got 150)"));
  RoughGwParams half;
  half.asperity_density = 1e9;
  CHECK_THROWS_WITH(RoughGwNormal(half), Catch::StartsWith("contact/asperity_radius: asperity_density and "
                                                           "asperity_radius must be given together"));
}

TEST_CASE("Two rough spheres pressed together follow the law in the engine", "[contact][rough][simulation]") {
  // Elastic, frictionless, no damping: the engine's normal force must be the law's force at the
  // engine's overlap, from a gap of 3 sigma to an overlap of 3 sigma, and the contact must be
  // found across the gap (the neighbour search takes the law's reach).
  const auto source = GENERATE(RoughCoefficients::table, RoughCoefficients::gw_solver);
  INFO("source " << to_string(source));
  const Material m = test::elastic_material(1.0, 0.0);
  RoughGwParams params;
  params.mu = 10.0;
  params.coefficients = source;
  const double r = 0.01, sigma_i = 1e-5;
  const double sigma = std::sqrt(2.0) * sigma_i;  // eq. 8
  Particles p;
  p.add(0, Vec3(0.0, 0.0, 0.0), r, m.density, 0, sigma_i);
  p.add(1, Vec3(2.0 * r + 4.0 * sigma, 0.0, 0.0), r, m.density, 0, sigma_i);
  auto simulation = rough_pair_simulation(std::move(p), m, params);
  Simulation& sim = *simulation;
  const RoughGwNormal law = bound_law(source, 10.0);  // the law on its own, bound to the same mu
  const double estar = test::effective_modulus(m), reff = 0.5 * r;
  const double speed = 2e-3;  // quasi-static: 2e-10 m per step
  int compared = 0;
  std::array<int, 4> seen{};
  for (int s = 0; s < 1500000; ++s) {
    Particles& q = sim.particles();
    for (std::size_t i = 0; i < 2; ++i) {
      q.velocity[i] = Vec3(q.id[i] == 0 ? 0.5 * speed : -0.5 * speed, 0.0, 0.0);
      q.angular_velocity[i].setZero();
    }
    sim.step();
    const std::size_t a = sim.find(0), b = sim.find(1);
    const double delta = 2.0 * r - (sim.particles().position[b] - sim.particles().position[a]).norm();
    if (delta > 3.0 * sigma) break;
    if (s % 1000 != 0) continue;
    const NormalResult want = law.evaluate(rough_contact(delta, reff, estar, sigma));
    const ContactSet& cs = sim.pair_contacts();
    double got = 0.0;
    ContactCase regime = ContactCase::none;
    for (std::size_t k = 0; k < cs.size(); ++k) {
      got = std::abs(cs.force[k].x());
      regime = cs.regime[k];
    }
    // The force was evaluated at the overlap after the drift: the same state.
    CHECK(got == Approx(want.force).epsilon(1e-9).margin(1e-12));
    CHECK(static_cast<int>(regime) == static_cast<int>(want.regime));
    ++seen[static_cast<int>(regime)];
    ++compared;
  }
  CHECK(compared > 100);
  CHECK(seen[3] > 10);  // case III across the gap
  CHECK(seen[2] > 10);
  CHECK(seen[1] > 10);
  // The engine's case statistics agree with the regime of its one contact.
  const CaseStatistics cases = contact_cases(sim.state());
  CHECK(cases.count[0] + cases.count[1] + cases.count[2] == 1);
}

TEST_CASE("rough-gw with mu from eq. 18 per contact", "[contact][rough][simulation]") {
  // mu = 8/3 sigma N sqrt(2 R* beta) (eq. 18). Two spheres pressed 1 sigma into each other.
  const double r = 0.01, sigma_i = 1e-5, beta = 1e-5;
  const double sigma = std::sqrt(2.0) * sigma_i, reff = 0.5 * r;
  const auto source = GENERATE(RoughCoefficients::table, RoughCoefficients::gw_solver);
  INFO("source " << to_string(source));
  const double mu_target = 7.0;
  const double n_asperities = mu_target / (8.0 / 3.0 * sigma * std::sqrt(2.0 * reff * beta));
  const Material m = test::elastic_material(1.0, 0.0);
  auto make = [&](double density_scale) {
    RoughGwParams params;
    params.asperity_density = n_asperities * density_scale;
    params.asperity_radius = beta;
    params.coefficients = source;
    Particles p;
    p.add(0, Vec3(0.0, 0.0, 0.0), r, m.density, 0, sigma_i);
    p.add(1, Vec3(2.0 * r - sigma, 0.0, 0.0), r, m.density, 0, sigma_i);
    return rough_pair_simulation(std::move(p), m, params);
  };
  auto sim = make(1.0);
  sim->compute_forces();
  const RoughGwNormal exact = bound_law(source, mu_target);
  const NormalResult want = exact.evaluate(rough_contact(sigma, reff, test::effective_modulus(m), sigma));
  REQUIRE(sim->pair_contacts().size() == 1);
  // The table source uses the nearest of 1,025 log-spaced mu sets: |d ln mu| <= 0.19 %, so P*
  // moves by less than 0.1 % (dP*/d ln mu < 0.5 on the tables). gw-solver interpolates at the
  // contact's own mu.
  CHECK(std::abs(sim->pair_contacts().force[0].x()) ==
        Approx(want.force).epsilon(source == RoughCoefficients::gw_solver ? 1e-9 : 1e-3));
  auto too_rough = make(20.0);  // mu = 140
  CHECK_THROWS_WITH(too_rough->compute_forces(), Catch::StartsWith("contact: eq. 18 gives mu = 140") &&
                                                     Catch::Contains("change asperity_density or asperity_radius"));
}
