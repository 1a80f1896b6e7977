// One set of property tests for every normal law (contact/laws.hpp): a law added to the
// registration table is added to Laws below and must pass all of them. The references are
// independent of the laws' code: Hertz's formula, finite differences of the law's own force,
// Newton's third law and momentum conservation in the engine, and the scalar path for the
// vector path.
#include "engine/contact/laws.hpp"
#include "engine/measure/measure.hpp"
#include "engine/simulation.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <tuple>

using namespace sdem;

namespace {

constexpr double kReff = 5e-3, kE = 2e9, kSigma = 2e-5;

double hertz_force(double delta) {
  return delta > 0.0 ? 4.0 / 3.0 * kE * std::sqrt(kReff) * std::pow(delta, 1.5) : 0.0;
}

// The laws under test, each with a name, the law, and the roughness its pairs get.
struct Hertz {
  static constexpr const char* kLabel = "hertz";
  static HertzNormal make() { return HertzNormal(HertzNormal::Params{}); }
};
template <RoughCoefficients C, int Mu>
struct Rough {
  static constexpr const char* kLabel = "rough-gw";
  static RoughGwNormal make() { return test::rough_law(Mu, C); }
};
struct RoughEq18 {  // mu per contact from eq. 18: about 10 for the pair below
  static constexpr const char* kLabel = "rough-gw eq. 18";
  static RoughGwNormal make() {
    RoughGwParams p;
    p.asperity_radius = 1e-5;
    p.asperity_density = 10.0 / (8.0 / 3.0 * kSigma * std::sqrt(2.0 * kReff * p.asperity_radius));
    return RoughGwNormal(p);
  }
};

template <class Law>
NormalResult at(const Law& law, double overlap, double sigma = kSigma) {
  return law.evaluate(kinematics(law, PairGeometry{sigma, kReff, kE}, overlap));
}

// Overlaps from beyond the reach to deep contact, finer near the case boundaries.
template <class Law>
std::vector<double> overlaps(const Law& law, double sigma = kSigma) {
  const double scale = sigma > 0.0 ? sigma : 1e-5;
  const double from = -law.reach(sigma) - 0.5 * scale, to = 6.0 * scale;
  std::vector<double> x;
  for (int i = 0; i <= 20000; ++i) x.push_back(from + (to - from) * i / 20000.0);
  return x;
}

}  // namespace

// Every law of the registration table, with the coefficient sources and mu values whose curves
// differ in kind (mu = 1 and 4: the monotone envelope's flat parts; mu = 60: beyond the paper).
using Laws = std::tuple<Hertz, Rough<RoughCoefficients::table, 10>, Rough<RoughCoefficients::table, 1>,
                        Rough<RoughCoefficients::table, 4>, Rough<RoughCoefficients::closed_form, 10>,
                        Rough<RoughCoefficients::gw_solver, 10>, Rough<RoughCoefficients::gw_solver, 60>, RoughEq18>;

TEMPLATE_LIST_TEST_CASE("Every law: continuous force, the stiffness its derivative, non-decreasing, never attractive",
                        "[contact][laws]", Laws) {
  const auto law = TestType::make();
  const std::vector<double> x = overlaps(law);
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    const NormalResult a = at(law, x[i]), b = at(law, x[i + 1]);
    const double h = x[i + 1] - x[i];
    INFO(TestType::kLabel << ": overlap " << x[i] << " m, force " << a.force << " -> " << b.force << " N");
    REQUIRE(a.force >= 0.0);
    REQUIRE(a.stiffness >= 0.0);
    REQUIRE(b.force >= a.force);  // monotone: more overlap never pushes less
    // |dF| <= h max(k): continuity, and the stiffness bounds the force's slope (2 % for the
    // curvature between the two points, plus rounding).
    REQUIRE(b.force - a.force <= 1.02 * h * std::max(a.stiffness, b.stiffness) + 1e-12 * b.force + 1e-18);
  }
}

TEMPLATE_LIST_TEST_CASE("Every law: no force beyond its reach, a contact inside it, Hertz's contact radius",
                        "[contact][laws]", Laws) {
  const auto law = TestType::make();
  const double reach = law.reach(kSigma);
  for (double gap : {reach * 1.0001 + 1e-12, 2.0 * reach + 1e-9, 1e-3}) {
    const NormalResult r = at(law, -gap);
    CHECK(r.force == 0.0);
    CHECK(r.stiffness == 0.0);
    CHECK(to_case(r.regime) == ContactCase::none);
  }
  const NormalResult inside = at(law, reach > 0.0 ? -0.5 * reach : 1e-9);
  CHECK(to_case(inside.regime) != ContactCase::none);
  // Every law reports the radius of the Hertz contact with its stiffness, k = 2 E* a: Mindlin's
  // tangential stiffness 8 G* a depends on it.
  for (double d : {0.3 * kSigma, 2.0 * kSigma, 5.0 * kSigma}) {
    const NormalResult r = at(law, d);
    CHECK(r.contact_radius == Approx(r.stiffness / (2.0 * kE)).epsilon(1e-12));
  }
}

TEMPLATE_LIST_TEST_CASE("Every law: Hertz for smooth pairs, and tends to Hertz deep in contact (eq. 39)",
                        "[contact][laws]", Laws) {
  const auto law = TestType::make();
  for (double d : {1e-7, 3e-6, 4e-5}) {
    INFO(TestType::kLabel << ": smooth pair at overlap " << d);
    CHECK(at(law, d, 0.0).force == Approx(hertz_force(d)).epsilon(1e-14));
  }
  CHECK(at(law, -1e-9, 0.0).force == 0.0);
  // alpha = sigma / delta = 1/2000: P* = 1 + b1 alpha + ..., b1 <= 2.51 for mu <= 50 (Table 1) and
  // about 3.0 at mu = 60 in the G-W solution.
  const double deep = 2000.0 * kSigma;
  CHECK(at(law, deep).force == Approx(hertz_force(deep)).epsilon(3.5 / 2000.0));
}

TEMPLATE_LIST_TEST_CASE("Every law: four contacts at once give each contact's scalar bits", "[contact][laws][simd]",
                        Laws) {
  const auto law = TestType::make();
  for (bool mixed : {false, true}) {  // mixed: one smooth lane among rough ones
    for (double base = -3.4; base < 8.0; base += 0.173) {
      NormalKinematics lane[simd::kLanes];
      double o[simd::kLanes], r[simd::kLanes], e[simd::kLanes], hc[simd::kLanes], sg[simd::kLanes], t0[simd::kLanes],
          t1[simd::kLanes];
      for (int i = 0; i < simd::kLanes; ++i) {
        const double sigma = mixed && i == 2 ? 0.0 : kSigma * (1.0 + 0.3 * i);
        const double reff = kReff * (1.0 + 0.1 * i);
        lane[i] = kinematics(law, PairGeometry{sigma, reff, kE}, base * kSigma * (1.0 + 0.2 * i));
        o[i] = lane[i].overlap;
        r[i] = reff;
        e[i] = kE;
        hc[i] = lane[i].half_compliance;
        sg[i] = sigma;
        t0[i] = lane[i].terms[0];
        t1[i] = lane[i].terms[1];
      }
      auto vec = [](const double* x) {
        simd::Real v;
        std::memcpy(&v, x, sizeof v);
        return v;
      };
      const NormalKinematicsT<simd::Real> k{vec(o), vec(r), vec(e), vec(hc), vec(sg), {vec(t0), vec(t1)}, !mixed};
      const NormalResultT<simd::Real> v = law.evaluate(k);
      // The pair loop runs the law through the view it hands out (RoughGwNormal::for_pair_loop):
      // the same bits, for vectors and for single contacts.
      NormalResultT<simd::Real> w = v;
      NormalResult w1[simd::kLanes];
      for (int i = 0; i < simd::kLanes; ++i) w1[i] = law.evaluate(lane[i]);
      if constexpr (requires { law.for_pair_loop(true, [](const auto&) {}); }) {
        law.for_pair_loop(!mixed, [&](const auto& view) {
          w = view.evaluate(k);
          for (int i = 0; i < simd::kLanes; ++i) w1[i] = view.evaluate(lane[i]);
        });
      }
      for (int i = 0; i < simd::kLanes; ++i) {
        const NormalResult s = law.evaluate(lane[i]);
        INFO(TestType::kLabel << ": lane " << i << ", overlap " << lane[i].overlap);
        CHECK(std::memcmp(&s.force, &v.force[i], sizeof(double)) == 0);
        CHECK(std::memcmp(&s.stiffness, &v.stiffness[i], sizeof(double)) == 0);
        CHECK(std::memcmp(&s.contact_radius, &v.contact_radius[i], sizeof(double)) == 0);
        CHECK(s.regime == v.regime[i]);
        CHECK(std::memcmp(&s.force, &w.force[i], sizeof(double)) == 0);
        CHECK(std::memcmp(&s.stiffness, &w.stiffness[i], sizeof(double)) == 0);
        CHECK(std::memcmp(&s.contact_radius, &w.contact_radius[i], sizeof(double)) == 0);
        CHECK(s.regime == w.regime[i]);
        CHECK(std::memcmp(&s.force, &w1[i].force, sizeof(double)) == 0);
        CHECK(std::memcmp(&s.stiffness, &w1[i].stiffness, sizeof(double)) == 0);
        CHECK(s.regime == w1[i].regime);
      }
    }
  }
}

TEMPLATE_LIST_TEST_CASE("Every law in the engine: equal and opposite forces whichever sphere comes first",
                        "[contact][laws][simulation]", Laws) {
  // Two unequal spheres pressed together obliquely, with spin: the pair's force on the first is
  // minus its force on the second (Newton's third law: momentum is conserved), and numbering the
  // spheres the other way round gives the same forces, bit for bit.
  ContactModel model{TestType::make(), SpringRolling{}};
  Material m = test::elastic_material(0.6, 0.4);
  m.rolling_friction = 0.05;
  auto run = [&](bool swapped) {
    Particles p;
    const double r0 = 0.004, r1 = 0.006, sigma_i = kSigma / std::sqrt(2.0);
    const Vec3 x0(0.0, 0.0, 0.0), x1 = Vec3(0.8, 0.5, 0.3).normalized() * (r0 + r1 - 0.3 * kSigma);
    if (!swapped) {
      p.add(0, x0, r0, m.density, 0, sigma_i);
      p.add(1, x1, r1, m.density, 0, sigma_i);
    } else {
      p.add(1, x1, r1, m.density, 0, sigma_i);
      p.add(0, x0, r0, m.density, 0, sigma_i);
    }
    for (std::size_t i = 0; i < 2; ++i) {
      p.velocity[i] = p.id[i] == 0 ? Vec3(0.01, -0.02, 0.005) : Vec3(-0.01, 0.0, 0.01);
      p.angular_velocity[i] = p.id[i] == 0 ? Vec3(1.0, 0.0, -2.0) : Vec3(0.0, 3.0, 0.5);
    }
    SimulationConfig c;
    c.time_step = 1e-7;
    c.reorder = false;
    auto sim = std::make_unique<Simulation>(std::move(p), Domain{}, std::vector<Material>{m}, model, c);
    sim->run(200);
    return sim;
  };
  const auto a = run(false), b = run(true);
  const Particles &pa = a->particles(), &pb = b->particles();
  const std::size_t a0 = a->find(0), a1 = a->find(1), b0 = b->find(0), b1 = b->find(1);
  REQUIRE(a->pair_contacts().active() == 1);
  CHECK(pa.force[a0] == -pa.force[a1]);
  CHECK(std::memcmp(pa.force[a0].data(), pb.force[b0].data(), 3 * sizeof(double)) == 0);
  CHECK(std::memcmp(pa.torque[a1].data(), pb.torque[b1].data(), 3 * sizeof(double)) == 0);
  CHECK(std::memcmp(pa.position[a1].data(), pb.position[b1].data(), 3 * sizeof(double)) == 0);
  const Vec3 p0 = pa.mass[a0] * pa.velocity[a0] + pa.mass[a1] * pa.velocity[a1];
  CHECK((momentum(a->state()) - p0).norm() <= 1e-15 * p0.norm());
}

TEST_CASE("fmadd rounds once, in every build and at every width", "[simd][contact]") {
  // a b = 1 - 2^-60 exactly; rounded to a double it is 1, so a multiply then an add gives 0 and
  // only a fused multiply-add gives -2^-60 (the rough law's polynomials rely on one rounding per
  // step for the same bits in the native and the portable build).
  const double a = 1.0 + std::ldexp(1.0, -30), b = 1.0 - std::ldexp(1.0, -30), c = -1.0;
  const double exact = -std::ldexp(1.0, -60);
  volatile double va = a;  // not folded at compile time
  CHECK(fmadd(static_cast<double>(va), b, c) == exact);
  const simd::Real v = fmadd(simd::splat(va), simd::splat(b), simd::splat(c));
  for (int i = 0; i < simd::kLanes; ++i) CHECK(v[i] == exact);
  // Lanes stay apart: a different product per lane.
  simd::Real x, y, z;
  for (int i = 0; i < simd::kLanes; ++i) {
    x[i] = va + i;
    y[i] = 3.0 - i;
    z[i] = 0.25 * i;
  }
  const simd::Real w = fmadd(x, y, z);
  for (int i = 0; i < simd::kLanes; ++i) CHECK(w[i] == std::fma(x[i], y[i], z[i]));
}
