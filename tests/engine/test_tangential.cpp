// Passivity of the contact law: closed normal-tangential loading cycles of one contact, driven
// kinematically, never return more energy than they took. Energy out = work of the contact
// force on the first body (trapezoidal rule) + the elastic energy left in the tangential spring,
// |F_s|^2 / (2 k_t); the normal force depends on the overlap alone, so its work closes. Hertz and
// the rough-gw law (crossing delta = 0, where the table source's stiffness jumps, and the -3 sigma
// reach). The control: the same cycles with a total-form spring F = -k_t(delta) xi, which does
// return more than it took — the path would catch the old spring.
#include "engine//contact/hertz.hpp"
#include "engine/contact/resolve.hpp"
#include "engine/contact/rolling.hpp"
#include "engine/contact/rough_gw.hpp"
#include "tests/support.hpp"

#include "ensemble/io/random_stream.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace sdem;

namespace {

constexpr double kR = 0.005, kE = 2.75e8, kG = 1.06e8, kMass = 1e-3, kDt = 1e-7;

struct Point {
  double overlap, slip;  // delta [m], tangential displacement of the first body [m]
};

struct Energy {
  double out = 0.0;        // work done by the contact on the first body [J]
  double stored = 0.0;     // elastic energy left in the tangential spring [J]
  double exchanged = 0.0;  // sum of |work| per step: the scale of the cycle [J]
  double net() const { return out + stored; }
};

template <class Law>
Energy cycle(const Law& law, double sigma, double mu, const std::vector<Point>& path, double friction, double damping,
             bool total_form = false) {
  const detail::PairParams<double> pp{kE, kG, friction, damping, 0.0};
  const V3<double> n{0.0, 0.0, 1.0}, t{1.0, 0.0, 0.0};
  V3<double> spring = V3<double>::zero(), theta = V3<double>::zero();
  double stiffness = 0.0, xi = 0.0;
  Energy e;
  // The force at the start: the normal force of the first overlap (no tangential history yet).
  (void)mu;  // the law carries its mu
  const PairGeometry g{sigma, kR, kE};
  const NormalResultT<double> start = law.evaluate(kinematics(law, g, path.front().overlap));
  V3<double> f_prev = n * (start.regime > 0.5 ? std::max(start.force, 0.0) : 0.0);
  const int steps = 4000;
  for (std::size_t leg = 1; leg < path.size(); ++leg) {
    const Point a = path[leg - 1], b = path[leg];
    for (int s = 1; s <= steps; ++s) {
      const double d_delta = (b.overlap - a.overlap) / steps, d_slip = (b.slip - a.slip) / steps;
      const double delta = a.overlap + (b.overlap - a.overlap) * s / steps;
      // The first body moves by d_slip along t and by -d_delta along n (towards the second).
      const V3<double> vc = t * (d_slip / kDt) - n * (d_delta / kDt);
      V3<double> f;
      if (!total_form) {
        detail::ContactHistory<double> h{spring, stiffness, theta};
        const detail::Resolved<double> r = detail::resolve<Law, NoRolling, double>(
            law, kinematics(law, g, delta), detail::ContactMotion<double>{n, vc, V3<double>::zero(), kMass}, pp, kDt,
            h);
        spring = h.spring;
        stiffness = h.spring_stiffness;
        f = r.force;
      } else {  // control: F_t = -k_t(delta) xi, no slip, no damping
        const NormalResultT<double> nr = law.evaluate(kinematics(law, g, delta));
        const bool on = nr.regime > 0.5;
        xi = on ? xi + d_slip : 0.0;
        stiffness = 8.0 * kG * nr.contact_radius;
        f = n * (on ? std::max(nr.force, 0.0) : 0.0) - t * (on ? stiffness * xi : 0.0);
        spring = t * (-stiffness * xi);
      }
      const V3<double> dx = t * d_slip - n * d_delta;
      const double w = 0.5 * (f_prev + f).dot(dx);
      e.out += w;
      e.exchanged += std::abs(w);
      f_prev = f;
    }
  }
  e.stored = stiffness > 0.0 ? spring.squared_norm() / (2.0 * stiffness) : 0.0;
  return e;
}

RoughGwNormal rough_law(RoughCoefficients source) { return test::rough_law(10.0, source); }

// A closed random cycle: `legs` targets with overlaps in [lo, hi] and slips in [-u, u], back to
// the start.
std::vector<Point> random_cycle(double lo, double hi, double u, int legs, std::uint32_t seed) {
  RandomStream rs(5, 0, seed, StreamId::other);
  std::vector<Point> p{{0.5 * (lo + hi), 0.0}};
  for (int i = 0; i < legs; ++i) {
    if (i % 2 == 0)
      p.push_back({lo + (hi - lo) * rs.uniform(), p.back().slip});  // normal move
    else
      p.push_back({p.back().overlap, u * (2.0 * rs.uniform() - 1.0)});  // tangential move
  }
  p.push_back({p.back().overlap, 0.0});
  p.push_back(p.front());
  return p;
}

}  // namespace

TEST_CASE("A tangential cycle at two normal loads returns no more energy than it took",
          "[contact][tangential][energy]") {
  const HertzNormal hertz;
  const double d1 = 2e-7, d2 = 1e-5, u = 2e-7;  // k_t rises sqrt(50) = 7x between the two overlaps
  // Slip at low k_t, load, release at high k_t, unload: the classic energy-making cycle of a
  // total-form spring.
  const std::vector<Point> path{{d1, 0.0}, {d1, u}, {d2, u}, {d2, 0.0}, {d1, 0.0}};
  const Energy inc = cycle(hertz, 0.0, 0.0, path, 1e6, 0.0);
  const Energy total = cycle(hertz, 0.0, 0.0, path, 1e6, 0.0, true);
  INFO("incremental: out " << inc.out << " J, stored " << inc.stored << " J; total form: out " << total.out
                           << " J, exchanged " << total.exchanged << " J");
  CHECK(inc.net() <= 1e-6 * inc.exchanged);
  // The total form returns about 1/2 (k2 - k1) u^2 more than it took.
  const double k1 = 8.0 * kG * std::sqrt(kR * d1), k2 = 8.0 * kG * std::sqrt(kR * d2);
  CHECK(total.net() == Approx(0.5 * (k2 - k1) * u * u).epsilon(0.01));
}

TEST_CASE("Random closed normal-tangential cycles are passive: Hertz and rough, across delta = 0 and the reach",
          "[contact][tangential][energy]") {
  const HertzNormal hertz;
  const double sigma = 2e-6;
  for (std::uint32_t seed = 0; seed < 12; ++seed) {
    for (double friction : {1e6, 0.3}) {
      for (double damping : {0.0, 0.2}) {
        INFO("seed " << seed << ", friction " << friction << ", damping " << damping);
        // Hertz: overlaps in and out of contact.
        const Energy h = cycle(hertz, 0.0, 0.0, random_cycle(-2e-6, 1e-5, 3e-7, 16, seed), friction, damping);
        CHECK(h.net() <= 1e-6 * h.exchanged + 1e-30);
        // Rough (table: the stiffness jumps at delta = 0; gw-solver: C1), between -3.5 sigma (out
        // of reach) and 3 sigma.
        for (RoughCoefficients source : {RoughCoefficients::table, RoughCoefficients::gw_solver}) {
          const RoughGwNormal law = rough_law(source);
          const Energy r =
              cycle(law, sigma, 10.0, random_cycle(-3.5 * sigma, 3.0 * sigma, 1e-6, 16, seed), friction, damping);
          CHECK(r.net() <= 1e-6 * r.exchanged + 1e-30);
        }
      }
    }
  }
  // The control on the same kind of path: the total-form spring makes energy on some of them (2 of 12).
  int made = 0;
  for (std::uint32_t seed = 0; seed < 12; ++seed) {
    const RoughGwNormal law = rough_law(RoughCoefficients::table);
    const Energy r = cycle(law, sigma, 10.0, random_cycle(-3.5 * sigma, 3.0 * sigma, 1e-6, 16, seed), 1e6, 0.0, true);
    if (r.net() > 1e-6 * r.exchanged) ++made;  // the threshold the passivity checks use
  }
  CHECK(made > 0);
}

TEST_CASE("On a flat part of the rough envelope k_n = 0: no tangential stiffness, no damping, nothing divided by it",
          "[contact][tangential][rough]") {
  // mu = 4, table source: the monotone envelope holds case III flat around alpha' = -2.4
  // (`sdem law --mu 4 --sigma 1 --radius 1 --modulus 1 --from -3 --to 0` gives stiffness 0 there
  // with a force of about 0.008 P_H(sigma)).
  const RoughGwNormal law = test::rough_law(4.0);
  const double sigma = 2e-6, delta = -2.4 * sigma;
  const NormalResultT<double> nr = law.evaluate(test::rough_contact(delta, kR, kE, sigma));
  REQUIRE(nr.stiffness == 0.0);
  REQUIRE(nr.force > 0.0);
  const detail::PairParams<double> pp{kE, kG, 0.5, 0.3, 0.0};
  const V3<double> n{0.0, 0.0, 1.0};
  V3<double> spring{1e-3, 0.0, 0.0}, theta = V3<double>::zero();  // a force carried from a stiffer state
  double stiffness = 50.0;
  detail::ContactHistory<double> h{spring, stiffness, theta};
  const detail::Resolved<double> r = detail::resolve<RoughGwNormal, NoRolling, double>(
      law, test::rough_contact(delta, kR, kE, sigma),
      detail::ContactMotion<double>{n, V3<double>{0.1, 0.0, -0.01}, V3<double>::zero(), kMass}, pp, kDt, h);
  spring = h.spring;
  stiffness = h.spring_stiffness;
  CHECK(std::isfinite(r.force.x));
  CHECK(std::isfinite(r.force.z));
  CHECK(r.normal_force == Approx(nr.force));  // gamma_n = a_d sqrt(m* k_n) = 0: no damping
  CHECK(r.tangential.squared_norm() == 0.0);  // k_t = 0 and gamma_t = 0
  CHECK(spring.squared_norm() == 0.0);        // the stored force rescaled by k_t / k_t,prev = 0
  CHECK(stiffness == 0.0);
}
