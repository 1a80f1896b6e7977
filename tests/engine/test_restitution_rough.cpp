// The coefficient of restitution of rough contacts depends on the impact speed (docs/PHYSICS.md,
// "Damping from a coefficient of restitution"): a_d is calibrated on Hertz, and the rough law's
// force-overlap curve is not a power law, so e = v_out / v_in moves with the dimensionless speed
// V = v sqrt(m* / (sigma P_H(sigma))). Measured on head-on collisions of two rough spheres, it
// stays within the documented band and tends to the requested e where the Hertz core dominates.
#include "engine/contact/rough_gw.hpp"

#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sdem;

namespace {

// Head-on collision of two equal rough spheres (sigma_i = sigma_r r each) at relative speed v;
// the separation speed once they are out of the law's reach.
double restitution(double v, double sigma_r, double requested) {
  const double r = 0.01;
  Material m = test::elastic_material(requested, 0.0);
  const double sigma_i = sigma_r * r, sigma = std::sqrt(2.0) * sigma_i, reach = 3.0 * sigma;
  Particles p;
  p.add(0, Vec3(0.0, 0.0, 0.0), r, m.density);
  p.add(1, Vec3(2.0 * r + reach + 1e-6, 0.0, 0.0), r, m.density);
  p.roughness[0] = p.roughness[1] = sigma_i;
  p.velocity[0] = Vec3(0.5 * v, 0.0, 0.0);
  p.velocity[1] = Vec3(-0.5 * v, 0.0, 0.0);
  ContactModel model;
  model.normal = test::rough_law(10.0);
  SimulationConfig c;
  c.time_step = 2e-7;
  Simulation sim(std::move(p), Domain{}, {m}, model, c);
  sim.compute_forces();
  auto gap = [&] {
    const Particles& q = sim.particles();
    return (q.position[sim.find(1)] - q.position[sim.find(0)]).norm() - 2.0 * r;
  };
  bool touched = false;
  for (int s = 0; s < 5'000'000; ++s) {
    sim.step();
    const double g = gap();
    if (g < reach) touched = true;
    if (touched && g > reach) break;  // out of reach again
  }
  REQUIRE(touched);
  sim.run(10);
  const Particles& q = sim.particles();
  return (q.velocity[sim.find(1)][0] - q.velocity[sim.find(0)][0]) / v;
}

}  // namespace

TEST_CASE("Restitution of rough contacts stays in its documented band and tends to the requested value",
          "[contact][rough][restitution]") {
  const double sigma_r = 0.005, requested = 0.5;
  // V = v sqrt(m* / (sigma P_H(sigma))), P_H(sigma) = 4/3 E* sqrt(R*) sigma^1.5.
  const Material m = test::elastic_material(requested, 0.0);
  const double r = 0.01, mass = m.density * 4.0 / 3.0 * kPi * r * r * r, meff = 0.5 * mass;
  const double sigma = std::sqrt(2.0) * sigma_r * r;
  const double ph = 4.0 / 3.0 * test::effective_modulus(m) * std::sqrt(0.5 * r) * std::pow(sigma, 1.5);
  const double scale = std::sqrt(meff / (sigma * ph));
  double at_high = 0.0;
  for (double V : {0.01, 0.1, 1.0, 10.0, 30.0}) {
    const double e = restitution(V / scale, sigma_r, requested);
    INFO("V = " << V << ": e = " << e);
    CHECK(e > 0.40);
    CHECK(e < 0.65);
    if (V == 30.0) at_high = e;
  }
  CHECK(at_high == Approx(requested).margin(0.04));
}
