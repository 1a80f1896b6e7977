#include "engine/particles/particles.hpp"

#include <type_traits>

namespace sdem {

void Particles::add(Index user_id, const Vec3& x, double r, double density, Index material_index, double roughness) {
  const double m = density * 4.0 / 3.0 * kPi * r * r * r;
  position.push_back(x);
  velocity.push_back(Vec3::Zero());
  angular_velocity.push_back(Vec3::Zero());
  force.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(0.4 * m * r * r);
  this->roughness.push_back(roughness);
  material.push_back(material_index);
  id.push_back(user_id);
}

void Particles::reserve(std::size_t n) {
  for_each_field([n](auto& column) { column.reserve(n); });
}

void Particles::permute(const std::vector<Index>& order) {
  for_each_field([&](auto& column) {
    if (column.empty()) return;
    std::remove_reference_t<decltype(column)> out(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) out[i] = column[order[i]];
    column = std::move(out);
  });
}

}  // namespace sdem
