// Coordination numbers against their definitions on two spheres: a contact in the law's reach
// counts in Z = 2C/N; it counts in the active coordination only while it carries a normal force
// (F_n > 0). Carrying nothing: a Hertz contact separating so fast that its damping would pull
// (clamped to zero by the no-attraction rule).
#include "engine/measure/measure.hpp"

#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sdem;

namespace {

// Two spheres of radius r overlapping by d along x, separating at relative speed v.
Coordination two_spheres(double d, double v) {
  const double r = 0.01;
  Particles p;
  Material m = test::elastic_material(0.1, 0.0);  // strong damping (e = 0.1)
  p.add(0, Vec3(0.05, 0.05, 0.05), r, m.density);
  p.add(1, Vec3(0.05 + 2.0 * r - d, 0.05, 0.05), r, m.density);
  p.velocity[0] = Vec3(-0.5 * v, 0.0, 0.0);
  p.velocity[1] = Vec3(0.5 * v, 0.0, 0.0);
  Domain dom;
  Simulation sim(std::move(p), dom, {m}, ContactModel{}, SimulationConfig{});
  sim.compute_forces();
  return coordination(sim.state());
}

}  // namespace

TEST_CASE("Active coordination counts only contacts that carry a normal force", "[measure][coordination]") {
  // At rest: one contact, carrying; Z = 2 * 1 / 2 = 1 for both counts.
  const Coordination rest = two_spheres(1e-5, 0.0);
  CHECK(rest.contacts == 1);
  CHECK(rest.carrying == 1);
  CHECK(rest.mean == Approx(1.0));
  CHECK(rest.active == Approx(1.0));
  // Separating fast: the damping term a_d sqrt(m* k) v exceeds the elastic force
  // 4/3 E* sqrt(R*) d^1.5 (here by orders of magnitude): F_n is clamped to 0.
  const Coordination separating = two_spheres(1e-8, 5.0);
  CHECK(separating.contacts == 1);
  CHECK(separating.carrying == 0);
  CHECK(separating.mean == Approx(1.0));
  CHECK(separating.active == 0.0);
}
