// Conservation laws of an elastic frictionless dense periodic gas: energy (kinetic + Hertz
// elastic) drifts less than 1e-4 relative over 10,000 steps; momentum is conserved to round-off.
#include "engine/measure/measure.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sdem;

TEST_CASE("Elastic frictionless periodic gas conserves energy and momentum", "[integrate][conservation]") {
  Domain d;
  d.periodic = {true, true, true};
  const double box = 0.12;
  d.length = Vec3(box, box, box);
  Material m = test::elastic_material(1.0, 0.0);
  Particles p = test::random_gas(400, box, 0.004, 0.006, m.density, 7, d);
  REQUIRE(p.size() == 400);
  RandomStream vs(7, 0, 0, StreamId::velocities);
  Vec3 mean = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] = Vec3(vs.normal(), vs.normal(), vs.normal());
    mean += p.mass[i] * p.velocity[i];
    mass += p.mass[i];
  }
  for (std::size_t i = 0; i < p.size(); ++i) p.velocity[i] -= mean / mass;
  SimulationConfig c;
  c.time_step = 2e-7;  // ~1/300 of a Hertz collision at 1 m/s for these spheres
  Simulation sim(std::move(p), d, {m}, ContactModel{}, c);
  sim.compute_forces();
  auto energy = [&] { return kinetic_energy(sim.state()) + test::hertz_elastic_energy(sim); };
  const double e0 = energy();
  double p_scale = 0.0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    p_scale += sim.particles().mass[i] * sim.particles().velocity[i].norm();
  std::size_t collisions_seen = 0;
  double worst = 0.0;
  for (int s = 0; s < 10000; ++s) {
    sim.step();
    collisions_seen = std::max(collisions_seen, sim.pair_contacts().active());
    if (s % 100 == 99) worst = std::max(worst, std::abs(energy() - e0) / e0);
  }
  CHECK(collisions_seen > 0);
  CHECK(std::abs(energy() - e0) / e0 < 1e-4);
  CHECK(worst < 1e-4);
  CHECK(momentum(sim.state()).norm() < 1e-12 * p_scale);
}
