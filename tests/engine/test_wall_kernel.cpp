// The sphere-wall loop evaluates kLanes contacts at a time. Each contact must get the bits it
// gets on its own (the loop's scalar path, one contact per call), whichever lanes it shares:
// forces, moments, history, overlap, stiffness, damping and case, for Hertz and the rough law,
// with and without rolling resistance, on a packing pressed against six servo walls.
#include "engine/contact/force_loop.hpp"
#include "engine/measure/measure.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cstring>
#include <variant>

using namespace sdem;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void require_same(const LineVector<double>& a, const LineVector<double>& b, const char* what) {
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO(what << " of wall contact " << k);
    REQUIRE(same_bits(a[k], b[k]));
  }
}

void require_same(const Vec3Column& a, const Vec3Column& b, const char* what) {
  require_same(a.x, b.x, what);
  require_same(a.y, b.y, what);
  require_same(a.z, b.z, what);
}

}  // namespace

TEST_CASE("Sphere-wall contacts get the same bits in a vector as one at a time", "[walls][simd][laws]") {
  for (const bool rough : {false, true}) {
    for (const bool rolling : {false, true}) {
      INFO((rough ? "rough-gw" : "hertz") << (rolling ? " with rolling" : ""));
      Domain d;
      const double box = 0.1;
      Material m = test::elastic_material(0.3, 0.4);
      m.rolling_friction = 0.1;
      Particles p = test::random_gas(300, box, 0.004, 0.006, m.density, 9, d);
      if (rough)
        for (std::size_t i = 0; i < p.size(); ++i) p.roughness[i] = (i % 7 == 0 ? 0.0 : 0.005) * p.radius[i];
      Wall servo;
      servo.control = WallControl::stress;
      servo.target_stress = 2e4;
      servo.max_speed = 0.2;
      servo.relaxation = 0.2;
      servo.roughness = rough ? 2e-5 : 0.0;
      std::vector<Wall> walls = box_walls(Vec3::Zero(), Vec3(box, box, box), servo);
      walls[0].roughness = walls[3].roughness = 0.0;  // smooth spheres on smooth walls: smooth lanes
      SimulationConfig c;
      c.local_damping = 0.4;
      ContactModel model;
      if (rough) model.normal = RoughGwNormal{};
      if (rolling) model.rolling = SpringRolling{};
      Simulation sim(std::move(p), d, {m}, model, c, walls);
      sim.run(12000);
      const State& s = sim.state();
      const std::size_t n = s.wall_pairs.size();
      REQUIRE(n > 3 * static_cast<std::size_t>(simd::kLanes));  // several full vectors and a tail
      ContactSet vector_set = s.wall_pairs, scalar_set = s.wall_pairs;
      auto kernel = [&](ContactSet* set) {
        const Particles& q = s.particles;
        return detail::WallKernel{q.position.data(),
                                  q.velocity.data(),
                                  q.angular_velocity.data(),
                                  q.radius.data(),
                                  q.mass.data(),
                                  q.roughness.data(),
                                  q.material.data(),
                                  s.walls.data(),
                                  &s.material_pairs,
                                  s.dt,
                                  set};
      };
      const detail::WallKernel vector_kernel = kernel(&vector_set), scalar_kernel = kernel(&scalar_set);
      std::visit(
          [&](const auto& normal, const auto& roll) {
            vector_kernel.run(normal, roll, 0, n);
            for (std::size_t k = 0; k < n; ++k) scalar_kernel.run(normal, roll, k, k + 1);  // the scalar path
          },
          s.model.normal, s.model.rolling);
      require_same(vector_set.force, scalar_set.force, "force");
      require_same(vector_set.moment, scalar_set.moment, "moment");
      require_same(vector_set.tangential, scalar_set.tangential, "tangential spring");
      require_same(vector_set.tangential_stiffness, scalar_set.tangential_stiffness, "k_t");
      require_same(vector_set.overlap, scalar_set.overlap, "overlap");
      require_same(vector_set.stiffness, scalar_set.stiffness, "stiffness");
      require_same(vector_set.damping, scalar_set.damping, "damping");
      if (rolling) {
        require_same(vector_set.rolling, scalar_set.rolling, "rolling rotation");
        require_same(vector_set.rolling_torque, scalar_set.rolling_torque, "rolling torque");
      }
      REQUIRE(vector_set.regime == scalar_set.regime);
      // Not vacuous: contacts in touch carry force and a tangential spring; with the rough law,
      // some are across a gap (case III).
      std::size_t touching = 0, gaps = 0;
      for (std::size_t k = 0; k < n; ++k) {
        touching += vector_set.regime[k] != ContactCase::none && vector_set.overlap[k] > 0.0;
        gaps += vector_set.regime[k] == ContactCase::III;
      }
      CHECK(touching > 20);
      if (rough) CHECK(gaps > 0);
      double spring = 0.0;
      for (std::size_t k = 0; k < n; ++k) spring += std::abs(vector_set.tangential.x[k]);
      CHECK(spring > 0.0);
    }
  }
}
