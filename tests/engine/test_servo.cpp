// Stress-controlled walls: six servo walls compress a loose cloud to the target stress within
// 1 %, never faster than their speed limit; the boundary stress then agrees with the
// Love-Weber stress from the contacts (static equilibrium of the box).
#include "engine/measure/measure.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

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
