// Stress-controlled walls: six servo walls compress a loose cloud to the target stress within
// 1 %, never faster than their speed limit; the boundary stress then agrees with the
// Love-Weber stress from the contacts (static equilibrium of the box).
#include "engine/measure/measure.hpp"
#include "engine/walls/servo.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <utility>

using namespace sdem;

TEST_CASE("Servo walls reach their target stress and respect their speed limit", "[walls][servo]") {
  Domain d;  // no periodic axes
  const double box = 0.1;
  Material m = test::elastic_material(0.3, 0.3);
  Particles p = test::random_gas(300, box, 0.004, 0.006, m.density, 9, d);
  REQUIRE(p.size() == 300);
  const double target = 2e4, vmax = 0.2;
  Wall servo;
  servo.control = WallControl::stress;
  servo.target_stress = target;
  servo.max_speed = vmax;
  servo.relaxation = 0.2;
  servo.material = 1;  // frictionless walls, as in a laboratory cell
  const std::vector<Wall> walls = box_walls(Vec3::Zero(), Vec3(box, box, box), servo);
  SimulationConfig c;
  c.local_damping = 0.4;
  Material wall_material = m;
  wall_material.friction = 0.0;
  Simulation sim(std::move(p), d, {m, wall_material}, ContactModel{}, c, walls);
  sim.compute_forces();
  double fastest = 0.0;
  bool reached = false;
  for (int s = 0; s < 400000 && !reached; ++s) {
    sim.step();
    for (const Wall& w : sim.walls()) fastest = std::max(fastest, std::abs(w.velocity));
    if (s % 200 == 0) {
      reached = unbalanced_force_ratio(sim.state()) < 1e-3;
      for (std::size_t w = 0; w < sim.walls().size(); ++w)
        reached = reached && std::abs(wall_stress(sim.state(), w) / target - 1.0) < 0.01;
    }
  }
  REQUIRE(reached);
  CHECK(fastest <= vmax);
  CHECK(fastest == Approx(vmax));  // the limit was active while the cloud was loose
  for (std::size_t w = 0; w < sim.walls().size(); ++w) {
    INFO("wall " << w);
    CHECK(wall_stress(sim.state(), w) == Approx(target).epsilon(0.01));
  }
  const Mat3 from_walls = boundary_stress(sim.state());
  const Mat3 from_contacts = contact_stress(sim.state());
  for (int q = 0; q < 3; ++q) CHECK(from_contacts(q, q) == Approx(from_walls(q, q)).epsilon(0.02));
  CHECK(porosity(sim.state()) > 0.3);
  CHECK(porosity(sim.state()) < 0.5);
}

TEST_CASE("A periodic cell servo brings the lateral stress to its target", "[boundary][servo]") {
  Domain d;
  d.periodic = {true, true, true};
  const double box = 0.08;
  d.length = Vec3(box, box, box);
  Material m = test::elastic_material(0.3, 0.3);
  Particles p = test::random_gas(250, box, 0.004, 0.006, m.density, 21, d);
  SimulationConfig c;
  c.local_damping = 0.4;
  Simulation sim(std::move(p), d, {m}, ContactModel{}, c);
  const double target = 1e4;
  for (int q = 0; q < 3; ++q) {
    sim.cell_servo()[q].active = true;
    sim.cell_servo()[q].target_stress = target;
    sim.cell_servo()[q].max_strain_rate = 2.0;
    sim.cell_servo()[q].relaxation = 0.2;
  }
  sim.compute_forces();
  bool reached = false;
  for (int s = 0; s < 400000 && !reached; ++s) {
    sim.step();
    for (int q = 0; q < 3; ++q) REQUIRE(std::abs(sim.domain().strain_rate[q]) <= 2.0);
    if (s % 200 == 0) {
      const Mat3 st = contact_stress(sim.state());
      reached = unbalanced_force_ratio(sim.state()) < 1e-3;
      for (int q = 0; q < 3; ++q) reached = reached && std::abs(st(q, q) / target - 1.0) < 0.01;
    }
  }
  CHECK(reached);
}

// The servos read each contact's k and gamma as the force loop stored them. They must be what
// the law and the damping model give for that contact when evaluated on their own (the scalar
// path of normal_response and damping_coefficient), bit for bit, for sphere pairs and walls.
TEST_CASE("The contact response the servos read is the law's own, for pairs and walls", "[servo][laws]") {
  for (const bool rough : {false, true}) {
    INFO((rough ? "rough-gw" : "hertz"));
    Domain d;
    const double box = 0.1;
    Material m = test::elastic_material(0.3, 0.3);
    Particles p = test::random_gas(300, box, 0.004, 0.006, m.density, 9, d);
    if (rough)
      for (std::size_t i = 0; i < p.size(); ++i) p.roughness[i] = 0.005 * p.radius[i];
    Wall servo;
    servo.control = WallControl::stress;
    servo.target_stress = 2e4;
    servo.max_speed = 0.2;
    servo.relaxation = 0.2;
    const std::vector<Wall> walls = box_walls(Vec3::Zero(), Vec3(box, box, box), servo);
    SimulationConfig c;
    c.local_damping = 0.4;
    ContactModel model;
    if (rough) model.normal = RoughGwNormal{};
    Simulation sim(std::move(p), d, {m}, model, c, walls);
    sim.run(20000);
    const State& s = sim.state();
    std::size_t active = 0, active_walls = 0;
    for (std::size_t k = 0; k < s.pairs.size(); ++k) {
      if (s.pairs.regime[k] == ContactCase::none) {
        CHECK(s.pairs.stiffness[k] == 0.0);
        continue;
      }
      ++active;
      const ContactConstants cc = pair_constants(s, s.pairs.first[k], s.pairs.second[k]);
      const double stiffness = normal_response(s, cc, s.pairs.overlap[k]).stiffness;
      REQUIRE(s.pairs.stiffness[k] == stiffness);
      REQUIRE(s.pairs.damping[k] == damping_coefficient(s, cc, stiffness));
    }
    for (std::size_t k = 0; k < s.wall_pairs.size(); ++k) {
      if (s.wall_pairs.regime[k] == ContactCase::none) continue;
      ++active_walls;
      const ContactConstants cc = wall_constants(s, s.wall_pairs.first[k], s.wall_pairs.second[k]);
      const double stiffness = normal_response(s, cc, s.wall_pairs.overlap[k]).stiffness;
      REQUIRE(s.wall_pairs.stiffness[k] == stiffness);
      REQUIRE(s.wall_pairs.damping[k] == damping_coefficient(s, cc, stiffness));
    }
    CHECK(active > 300);  // the cloud has been compressed into a packing
    CHECK(active_walls > 20);
  }
}

// A proportional servo that must follow a moving specimen lags behind its target by a steady
// error. Plant: the wall presses a linear spring k [N/m] whose far end recedes at u [m/s] (a
// specimen dilating laterally). With the wall moving inward at v, the stress changes each step by
// k (v - u) dt / A; the servo removes the fraction f = relaxation x gain_scale of the error, so in
// the steady state f e = k u dt / A, e = k u dt_ref / (relaxation A) with dt_ref = dt / gain_scale:
// the same error at every time step once gain_scale follows dt (walls/servo.hpp). The cell servo,
// the same law on a strain rate against a stiffness K [Pa], lags by e = K edot dt_ref / relaxation.
TEST_CASE("A servo's steady lag behind a receding specimen does not grow with the time step", "[walls][servo]") {
  const double k = 2e7, area = 0.01, u = 1e-3, relaxation = 0.2, dt_ref = 1e-6;
  const double expected = k * u * dt_ref / (relaxation * area);  // [Pa]
  auto wall_lag = [&](double dt, double gain_scale) {
    Wall w;
    w.control = WallControl::stress;
    w.target_stress = 5e6;
    w.max_speed = 1.0;
    w.relaxation = relaxation;
    w.normal_sign = +1;  // inward = +velocity
    double stress = w.target_stress;
    for (int s = 0; s < 20000; ++s) {
      w.velocity = servo_wall_velocity(w, stress, area, k, 0.0, dt, gain_scale);
      stress += k * (w.normal_sign * w.velocity - u) * dt / area;
    }
    return w.target_stress - stress;
  };
  auto cell_lag = [&](double dt, double gain_scale) {
    CellServo c;
    c.active = true;
    c.target_stress = 5e6;
    c.max_strain_rate = 10.0;
    c.relaxation = relaxation;
    const double stiffness = 1e9, edot = 1e-3;  // [Pa], the specimen's own rate of relaxing sigma_kk [1/s]
    double stress = c.target_stress, rate = 0.0;
    for (int s = 0; s < 20000; ++s) {
      rate = servo_cell_rate(c, stress, rate, stiffness, 0.0, dt, gain_scale);
      stress += stiffness * (-rate - edot) * dt;  // compression (rate < 0) raises sigma_kk
    }
    return std::pair{c.target_stress - stress, stiffness * edot * dt_ref / relaxation};
  };
  for (const double safety : {0.2, 0.3, 0.5}) {
    INFO("safety " << safety);
    const double scale = safety / kServoReferenceSafety, dt = dt_ref * scale;
    CHECK(wall_lag(dt, scale) == Approx(expected).epsilon(1e-6));
    const auto [lag, cell_expected] = cell_lag(dt, scale);
    CHECK(lag == Approx(cell_expected).epsilon(1e-6));
    // A gain per step (the rule before physics identity 9) lags in proportion to dt.
    CHECK(wall_lag(dt, 1.0) == Approx(expected * scale).epsilon(1e-6));
  }
  // The fraction is capped at the whole error: a gain scale that would overshoot removes it all.
  CHECK(servo_fraction(0.4, 5.0) == 1.0);
  CHECK(servo_fraction(0.2, 1.0) == 0.2);
}
