#include "engine/particles/particles.hpp"

namespace sdem {

void Particles::add(Index user_id, const Vec3& x, double r, double density, Index material_index,
                    double sigma) {
  const double m = density * 4.0 / 3.0 * kPi * r * r * r;
  position.push_back(x);
  velocity.push_back(Vec3::Zero());
  angular_velocity.push_back(Vec3::Zero());
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(0.4 * m * r * r);
  roughness.push_back(sigma);
  material.push_back(material_index);
  id.push_back(user_id);
}

void Particles::reserve(std::size_t n) {
  position.reserve(n);
  velocity.reserve(n);
  angular_velocity.reserve(n);
  force.reserve(n);
  torque.reserve(n);
  radius.reserve(n);
  mass.reserve(n);
  inertia.reserve(n);
  roughness.reserve(n);
  material.reserve(n);
  id.reserve(n);
}

}  // namespace sdem
