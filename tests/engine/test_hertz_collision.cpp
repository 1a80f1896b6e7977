// Head-on collisions against Hertz theory (no damping) and against the requested coefficient of
// restitution (with damping).
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sdem;

namespace {

struct Collision {
  double max_overlap = 0.0;  // [m]
  double duration = 0.0;     // [s]
  double v_before = 0.0;     // approach speed [m/s]
  double v_after = 0.0;      // separation speed [m/s]
};

// Two equal spheres approaching along x at relative speed v, or one sphere hitting a wall.
Collision collide(const Material& m, double radius, double v, bool wall, double r2 = -1.0) {
  if (r2 < 0.0) r2 = radius;
  Particles p;
  const double gap = 1e-4;
  p.add(0, Vec3(0.0, 0.0, 0.0), radius, m.density);
  std::vector<Wall> walls;
  if (wall) {
    Wall w;
    w.axis = 0;
    w.normal_sign = -1;  // particles lie below the plane x = radius + gap
    w.position = radius + gap;
    walls.push_back(w);
    p.velocity[0] = Vec3(v, 0.0, 0.0);
  } else {
    p.add(1, Vec3(radius + r2 + gap, 0.0, 0.0), r2, m.density);
    p.velocity[0] = Vec3(0.5 * v, 0.0, 0.0);
    p.velocity[1] = Vec3(-0.5 * v, 0.0, 0.0);
  }
  SimulationConfig c;
  // Hertz contact time for these parameters is ~1e-4 s; resolve it with ~2000 steps.
  c.time_step = 5e-8;
  Simulation sim(std::move(p), Domain{}, {m}, ContactModel{}, c, walls);
  sim.compute_forces();
  auto overlap = [&] {
    const Particles& q = sim.particles();
    if (wall) return q.position[0][0] + q.radius[0] - (radius + gap);
    return q.radius[0] + q.radius[1] - (q.position[1] - q.position[0]).norm();
  };
  auto rel_speed = [&] {
    const Particles& q = sim.particles();
    if (wall) return q.velocity[0][0];
    const std::size_t i0 = sim.find(0), i1 = sim.find(1);
    return q.velocity[i0][0] - q.velocity[i1][0];
  };
  Collision out;
  out.v_before = rel_speed();
  double prev = overlap(), t_start = -1.0;
  for (int s = 0; s < 2000000; ++s) {
    sim.step();
    const double now = overlap();
    out.max_overlap = std::max(out.max_overlap, now);
    if (prev <= 0.0 && now > 0.0) t_start = sim.time() - sim.time_step() * now / (now - prev);
    if (prev > 0.0 && now <= 0.0) {
      const double t_end = sim.time() - sim.time_step() * now / (now - prev);
      out.duration = t_end - t_start;
      break;
    }
    prev = now;
  }
  sim.run(100);  // let any damping force vanish: separation at constant speed
  out.v_after = -rel_speed();
  return out;
}

// Hertz theory for a head-on impact: delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5),
// duration = 2.94328 delta_max / v (Johnson, Contact Mechanics, sec. 11.4).
void expect_hertz(const Collision& c, double meff, double estar, double reff, double v) {
  const double dmax = std::pow(15.0 * meff * v * v / (16.0 * estar * std::sqrt(reff)), 0.4);
  const double tc = 2.94328 * dmax / v;
  CHECK(c.max_overlap == Approx(dmax).epsilon(0.01));
  CHECK(c.duration == Approx(tc).epsilon(0.01));
  CHECK(c.v_after == Approx(v).epsilon(1e-4));  // elastic: speed fully recovered
}

}  // namespace

TEST_CASE("Head-on collision of two Hertz spheres matches Hertz theory", "[contact][hertz]") {
  const Material m = test::elastic_material(1.0, 0.0);
  const double r = 0.01, v = 0.5;
  const double mass = m.density * 4.0 / 3.0 * kPi * r * r * r;
  const Collision c = collide(m, r, v, false);
  expect_hertz(c, 0.5 * mass, test::effective_modulus(m), 0.5 * r, v);
}

TEST_CASE("Head-on collision of unequal Hertz spheres matches Hertz theory", "[contact][hertz]") {
  const Material m = test::elastic_material(1.0, 0.0);
  const double r1 = 0.01, r2 = 0.02, v = 0.3;
  const double m1 = m.density * 4.0 / 3.0 * kPi * r1 * r1 * r1;
  const double m2 = m.density * 4.0 / 3.0 * kPi * r2 * r2 * r2;
  const Collision c = collide(m, r1, v, false, r2);
  expect_hertz(c, m1 * m2 / (m1 + m2), test::effective_modulus(m), r1 * r2 / (r1 + r2), v);
}

TEST_CASE("A sphere hitting a wall matches Hertz theory with the wall as infinite radius", "[contact][hertz][wall]") {
  const Material m = test::elastic_material(1.0, 0.0);
  const double r = 0.01, v = 0.5;
  const double mass = m.density * 4.0 / 3.0 * kPi * r * r * r;
  const Collision c = collide(m, r, v, true);
  expect_hertz(c, mass, test::effective_modulus(m), r, v);
}

TEST_CASE("Damped collisions give the requested coefficient of restitution", "[contact][damping]") {
  const double e = GENERATE(0.3, 0.5, 0.7, 0.9);
  const double v = GENERATE(0.05, 1.0);
  const bool wall = GENERATE(false, true);
  const Material m = test::elastic_material(e, 0.0);
  const Collision c = collide(m, 0.01, v, wall);
  INFO("e = " << e << ", v = " << v << ", wall = " << wall);
  CHECK(c.v_after / c.v_before == Approx(e).epsilon(0.02));
}
