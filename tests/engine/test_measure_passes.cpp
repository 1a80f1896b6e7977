// The per-step measurement passes (the cell servo's Love-Weber stress and axis response, the
// laboratory's overlap guard) run in vector form. Each must give the bits of its definition
// written plainly, one contact and one component at a time in contact order (docs/PHYSICS.md,
// "Measurements"; measure/measure.hpp), on packings with periodic axes, walls and both laws.
#include "engine/measure/measure.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace sdem;

namespace {

// Love-Weber sums (without the volume) and the axes' response, scalar, in contact order.
Mat3 reference_stress(const State& st, CellResponse* response) {
  const Particles& p = st.particles;
  const ContactSet& c = st.pairs;
  Mat3 s = Mat3::Zero();
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.regime[k] == ContactCase::none) continue;
    const Vec3 l = st.domain.minimum_image(p.position[c.first[k]] - p.position[c.second[k]]);
    const Vec3 f = c.force[k];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s(i, j) += f[i] * l[j];
    if (response == nullptr) continue;
    const double stiffness = c.stiffness[k];
    const double len2 = l.squaredNorm();
    if (stiffness <= 0.0 || len2 == 0.0) continue;
    for (int q = 0; q < 3; ++q) {
      const double w = (l[q] * l[q]) * (l[q] * l[q]) / len2;
      response->stiffness[q] += stiffness * w;
      response->damping[q] += c.damping[k] * w;
    }
  }
  const ContactSet& w = st.wall_pairs;
  for (std::size_t k = 0; k < w.size(); ++k) {
    if (w.regime[k] == ContactCase::none) continue;
    const Wall& wall = st.walls[w.second[k]];
    Vec3 arm = Vec3::Zero();
    arm[wall.axis] = wall.normal_sign * (p.radius[w.first[k]] - 0.5 * w.overlap[k]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s(i, j) += w.force[k][i] * arm[j];
  }
  return s;
}

double reference_overlap(const State& st) {
  const std::vector<double>& r = st.particles.radius;
  double worst = 0.0;
  for (std::size_t k = 0; k < st.pairs.size(); ++k) {
    const double d = st.pairs.overlap[k];
    if (d > 0.0) worst = std::max(worst, d / std::min(r[st.pairs.first[k]], r[st.pairs.second[k]]));
  }
  for (std::size_t k = 0; k < st.wall_pairs.size(); ++k)
    if (st.wall_pairs.overlap[k] > 0.0) worst = std::max(worst, st.wall_pairs.overlap[k] / r[st.wall_pairs.first[k]]);
  return worst;
}

void check_bits(const State& s) {
  const double volume = sample_box(s).volume();
  CellResponse expected_response{Vec3::Zero(), Vec3::Zero()};
  const Mat3 expected = reference_stress(s, &expected_response);
  const Mat3 stress = contact_stress(s);
  const CellLoad load = cell_load(s);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      INFO("stress " << i << j);
      REQUIRE(stress(i, j) == expected(i, j) / volume);
      REQUIRE(load.stress(i, j) == expected(i, j) / volume);
    }
    INFO("axis " << i);
    REQUIRE(load.response.stiffness[i] == expected_response.stiffness[i] / volume);
    REQUIRE(load.response.damping[i] == expected_response.damping[i] / volume);
  }
  REQUIRE(max_relative_overlap(s) == reference_overlap(s));
  // Not a vacuous comparison: the sums have terms on every axis.
  CHECK(expected.diagonal().minCoeff() > 0.0);
  CHECK(expected_response.stiffness.minCoeff() > 0.0);
  CHECK(reference_overlap(s) > 0.0);
}

}  // namespace

TEST_CASE("The per-step measurement passes give their definitions' bits", "[measure][servo]") {
  for (const bool rough : {false, true}) {
    for (const bool lateral : {false, true}) {
      INFO((rough ? "rough-gw" : "hertz") << (lateral ? ", periodic x y and walls on z" : ", periodic cell"));
      const double box = 0.08;
      Domain d;
      d.periodic = {true, true, !lateral};
      d.length = Vec3(box, box, lateral ? 0.0 : box);
      Material m = test::elastic_material(0.3, 0.3);
      Particles p = test::random_gas(250, box, 0.004, 0.006, m.density, 21, d);
      if (rough)
        for (std::size_t i = 0; i < p.size(); ++i) p.roughness[i] = 0.005 * p.radius[i];
      std::vector<Wall> walls;
      if (lateral) {
        Wall servo;
        servo.control = WallControl::stress;
        servo.target_stress = 1e4;
        servo.max_speed = 0.5;
        servo.relaxation = 0.2;
        for (const Wall& w : box_walls(Vec3::Zero(), Vec3(box, box, box), servo))
          if (w.axis == 2) walls.push_back(w);
      }
      SimulationConfig c;
      c.local_damping = 0.4;
      ContactModel model;
      if (rough) model.normal = RoughGwNormal{};
      Simulation sim(std::move(p), d, {m}, model, c, walls);
      for (int q = 0; q < (lateral ? 2 : 3); ++q) {
        sim.cell_servo()[q].active = true;
        sim.cell_servo()[q].target_stress = 1e4;
        sim.cell_servo()[q].max_strain_rate = 2.0;
        sim.cell_servo()[q].relaxation = 0.2;
      }
      sim.run(6000);
      check_bits(sim.state());
      sim.run(2000);
      check_bits(sim.state());
    }
  }
}
