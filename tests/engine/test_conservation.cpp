// Conservation laws of an elastic frictionless dense periodic gas: energy (kinetic + Hertz
// elastic) drifts less than 1e-4 relative over 10,000 steps; momentum is conserved to round-off.
// The stable time step against the instability of a dense frictional lattice.
#include "engine/contact/laws.hpp"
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

TEST_CASE("elastic_energy: Hertz's closed form, and kinetic + elastic energy conserved under the rough law",
          "[integrate][conservation][energy]") {
  // The frictionless elastic gas above, first with Hertz (the measure against (8/15) E* sqrt(R*)
  // delta^(5/2) at every contact), then with the rough law, whose force has no closed-form
  // integral: the conservation of kinetic + measured elastic energy checks the quadrature.
  for (const bool rough : {false, true}) {
    INFO((rough ? "rough-gw" : "hertz"));
    Domain d;
    d.periodic = {true, true, true};
    const double box = 0.12;
    d.length = Vec3(box, box, box);
    Material m = test::elastic_material(1.0, 0.0);
    Particles p = test::random_gas(400, box, 0.004, 0.006, m.density, 11, d);
    if (rough)
      for (std::size_t i = 0; i < p.size(); ++i) p.roughness[i] = 0.01 * p.radius[i];
    RandomStream vs(11, 0, 0, StreamId::velocities);
    for (std::size_t i = 0; i < p.size(); ++i) p.velocity[i] = Vec3(vs.normal(), vs.normal(), vs.normal());
    SimulationConfig c;
    c.time_step = 2e-7;
    Simulation sim(std::move(p), d, {m}, make_contact_model(rough ? "rough-gw" : "hertz", false, "law"), c);
    sim.compute_forces();
    auto energy = [&] { return kinetic_energy(sim.state()) + elastic_energy(sim.state()); };
    const double e0 = energy();
    double worst = 0.0, stored = 0.0;
    for (int s = 0; s < 10000; ++s) {
      sim.step();
      if (s % 100 != 99) continue;
      const double el = elastic_energy(sim.state());
      stored = std::max(stored, el);
      if (!rough) CHECK(el == Approx(test::hertz_elastic_energy(sim)).epsilon(1e-6).margin(1e-15));
      worst = std::max(worst, std::abs(energy() - e0) / e0);
    }
    CHECK(stored > 1e-4 * e0);  // contacts held energy at the samples
    CHECK(worst < 1e-4);
  }
}

namespace {

// A compressed FCC lattice (Z = 12, overlap 2 % of r) whose contacts stick (friction 1e9, no
// damping), given random velocities and spins, at the automatic dt = factor x the stable estimate.
// Returns the largest kinetic energy over `steps` steps relative to the start [-]: bounded while
// the integration is stable, growing without bound once dt passes 2 / omega_max of the coupled
// translational-rotational system.
double fcc_energy_growth(double factor, int steps, double* dt = nullptr, double* pair_bound = nullptr) {
  const double r = 0.005, overlap = 0.02 * r;
  const int n = 3;
  Particles p = test::fcc_lattice(n, r, overlap, 2500.0);
  RandomStream vs(3, 0, 0, StreamId::velocities);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] = 1e-4 * Vec3(vs.normal(), vs.normal(), vs.normal());
    p.angular_velocity[i] = 1e-4 / r * Vec3(vs.normal(), vs.normal(), vs.normal());
  }
  Domain d;
  d.periodic = {true, true, true};
  d.length = Vec3::Constant(n * (2.0 * r - overlap) * std::sqrt(2.0));
  Material m = test::elastic_material(1.0, 1e9);
  SimulationConfig c;
  c.time_step_safety = factor;
  Simulation sim(std::move(p), d, {m}, ContactModel{}, c);
  sim.compute_forces();
  if (dt) *dt = sim.time_step();
  if (pair_bound) {  // 2 sqrt(m* / k_n) of one contact: the bound before physics version 4
    const double mass = sim.particles().mass[0], rs = 0.5 * r;
    const double kn = 2.0 * test::effective_modulus(m) * std::sqrt(rs * overlap);
    *pair_bound = 2.0 * std::sqrt(0.5 * mass / kn);
  }
  auto rotational = [&] {
    double e = 0.0;
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      e += 0.5 * sim.particles().inertia[i] * sim.particles().angular_velocity[i].squaredNorm();
    return e;
  };
  const double e0 = kinetic_energy(sim.state()) + rotational();
  double worst = 0.0;
  for (int s = 0; s < steps; ++s) {
    sim.step();
    worst = std::max(worst, (kinetic_energy(sim.state()) + rotational()) / e0);
    if (!(worst < 1e6)) break;
  }
  return worst;
}

}  // namespace

TEST_CASE("The stable time step bounds the fastest mode of a dense frictional lattice", "[integrate][time_step]") {
  // The estimate is a bound (stable at 1x) and a tight one (unstable at 2x): the tangential springs
  // turn the spheres, and that mode is the fastest of a Z = 12 lattice.
  double dt = 0.0, pair_bound = 0.0;
  CHECK(fcc_energy_growth(1.0, 20000, &dt, &pair_bound) < 2.0);
  CHECK(fcc_energy_growth(2.0, 20000) > 1e3);
  // The bound of one contact's normal mode alone (before physics version 4) is 6x too large:
  // half of it is already unstable.
  CHECK(pair_bound > 5.0 * dt);
  CHECK(fcc_energy_growth(0.5 * pair_bound / dt, 20000) > 1e3);
}

namespace {

// The worst |E - E0| over `steps` steps of a frictionless elastic system (no damping, restitution
// 1) under the automatic time step at `factor` of the stable estimate, relative to its kinetic
// energy at the start [-]: a compressed FCC lattice (all contacts persistent) or a gas (contacts
// made and broken). Hertz, or the rough law at sigma = 0.01 r.
double energy_error(bool lattice, double modulus, bool rough, double factor, int steps) {
  Domain d;
  d.periodic = {true, true, true};
  Material m = test::elastic_material(1.0, 0.0);
  m.youngs_modulus = modulus;
  Particles p;
  RandomStream vs(5, 0, 0, StreamId::velocities);
  double speed = 1.0;
  if (lattice) {
    const double r = 0.005, overlap = 0.005 * r;
    const int n = 3;
    p = test::fcc_lattice(n, r, overlap, m.density);
    d.length = Vec3::Constant(n * (2.0 * r - overlap) * std::sqrt(2.0));
    speed = 1e-3;
  } else {
    d.length = Vec3::Constant(0.12);
    p = test::random_gas(600, 0.12, 0.004, 0.006, m.density, 5, d);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.velocity[i] = speed * Vec3(vs.normal(), vs.normal(), vs.normal());
    if (rough) p.roughness[i] = 0.01 * p.radius[i];
  }
  SimulationConfig c;
  c.time_step_safety = factor;
  Simulation sim(std::move(p), d, {m}, make_contact_model(rough ? "rough-gw" : "hertz", false, "law"), c);
  sim.compute_forces();
  auto energy = [&] { return kinetic_energy(sim.state()) + elastic_energy(sim.state()); };
  const double e0 = energy(), k0 = kinetic_energy(sim.state());
  double worst = 0.0;
  for (int s = 0; s < steps; ++s) {
    sim.step();
    if (lattice || s % 10 == 9) worst = std::max(worst, std::abs(energy() - e0) / k0);
  }
  return worst;
}

}  // namespace

TEST_CASE("The time-step margin: energy of elastic systems at 0.25 and 0.5 of the stable step",
          "[integrate][time_step][conservation]") {
  // Velocity Verlet conserves a shadow energy that differs from the true one by O(dt^2): the
  // error at twice the factor is 4x (the lattice, whose contacts persist, to within 10 %), and at
  // the largest factor studied (0.5, docs/PHYSICS.md "Time-step margin") it stays a small
  // fraction of the motion's energy for E = 1 and 70 GPa, Hertz and the rough law; a gas, whose
  // contacts open and close, stays within 1 % of its energy.
  for (const double modulus : {1e9, 7e10})
    for (const bool rough : {false, true}) {
      INFO("E " << modulus << (rough ? " rough-gw" : " hertz"));
      const double quarter = energy_error(true, modulus, rough, 0.25, 1500);
      const double half = energy_error(true, modulus, rough, 0.5, 1500);
      CHECK(half / quarter == Approx(4.0).epsilon(0.1));
      CHECK(half < 0.02);
      CHECK(energy_error(false, modulus, rough, 0.5, 1500) < 0.01);
    }
}
