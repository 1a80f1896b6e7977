// Tangential behaviour: the Coulomb limit is never exceeded, and a sphere sliding on a floor
// under gravity ends rolling without slip at 5/7 of its initial speed (rigid-body mechanics of a
// uniform sphere: angular momentum about the contact point is conserved).
#include "engine/contact/tangential.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sdem;

TEST_CASE("rotate_into_plane keeps the length and removes the normal part", "[contact][history]") {
  const Vec3 n = Vec3(1.0, 2.0, 2.0).normalized();
  Vec3 h(0.3, -0.2, 0.5);
  const double len = h.norm();
  rotate_into_plane(h, n);
  CHECK(std::abs(h.dot(n)) < 1e-15);
  CHECK(h.norm() == Approx(len).epsilon(1e-14));
  Vec3 zero = Vec3::Zero();
  rotate_into_plane(zero, n);
  CHECK(zero.norm() == 0.0);
  Vec3 in_plane = n.cross(Vec3(0.0, 0.0, 1.0));
  const Vec3 before = in_plane;
  rotate_into_plane(in_plane, n);
  CHECK((in_plane - before).norm() < 1e-15);
}

TEST_CASE("A sphere sliding on a floor obeys Coulomb and ends rolling at 5/7 v0", "[contact][friction][wall]") {
  const double friction = 0.3, r = 0.01, v0 = 1.0, g = 9.81;
  Material m = test::elastic_material(0.5, friction);
  Particles p;
  // Start resting on the floor at (almost) the static overlap: m g = 4/3 E* sqrt(r) d^(3/2).
  const double mass = m.density * 4.0 / 3.0 * kPi * r * r * r;
  const double estar = test::effective_modulus(m);
  const double d_static = std::pow(3.0 * mass * g / (4.0 * estar * std::sqrt(r)), 2.0 / 3.0);
  p.add(0, Vec3(0.0, 0.0, r - d_static), r, m.density);
  p.velocity[0] = Vec3(v0, 0.0, 0.0);
  Wall floor;
  floor.axis = 2;
  floor.normal_sign = +1;
  floor.position = 0.0;
  SimulationConfig c;
  c.time_step = 2e-6;
  c.gravity = Vec3(0.0, 0.0, -g);
  Simulation sim(std::move(p), Domain{}, {m}, ContactModel{}, c, {floor});
  sim.compute_forces();

  // Sliding lasts 2 v0 / (7 mu g) = 0.097 s; run 0.2 s.
  double worst = 0.0;
  const int steps = 100000;
  for (int s = 0; s < steps; ++s) {
    sim.step();
    const ContactSet& wc = sim.wall_contacts();
    for (std::size_t k = 0; k < wc.size(); ++k) {
      const Vec3 n(0.0, 0.0, 1.0);
      const Vec3 f = wc.force[k];
      const double fn = n.dot(f);
      const double ft = (f - n * n.dot(f)).norm();
      if (fn > 0.0) worst = std::max(worst, ft / (friction * fn));
    }
  }
  CHECK(worst <= 1.0 + 1e-12);
  CHECK(worst > 0.99);  // it did slide at the limit
  const Particles& q = sim.particles();
  const double vx = q.velocity[0][0], wy = q.angular_velocity[0][1];
  // No slip at the contact point: v + omega x (-r e_z) = 0, i.e. v_x = omega_y r.
  CHECK(vx == Approx(wy * r).epsilon(1e-3));
  CHECK(vx == Approx(5.0 / 7.0 * v0).epsilon(0.01));
}
