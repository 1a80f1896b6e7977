#pragma once
/// Mindlin tangential spring with history, Coulomb limit, and the tangent-plane rotation.
#include "engine/core/types.hpp"

#include <cmath>

namespace sdem {

/// Rotates a history vector into the tangent plane of the current normal n (unit), keeping its
/// length: the spring neither grows nor shrinks when the contact rolls (docs/PHYSICS.md).
inline void rotate_into_plane(Vec3& h, const Vec3& n) noexcept {
  const double len2 = h.squaredNorm();
  if (len2 == 0.0) return;
  h -= n * n.dot(h);
  const double proj2 = h.squaredNorm();
  if (proj2 > 0.0) h *= std::sqrt(len2 / proj2);
}

/// Mindlin's no-slip tangential stiffness k_t = 8 G* a with a viscous part and a Coulomb cap.
struct MindlinTangential {
  /// Advances the tangential displacement xi [m] by v_t dt and returns the tangential force on
  /// the first sphere [N]. When |F_t| would exceed friction x normal_force the contact slides: the
  /// spring force is scaled to the limit, the damping part is dropped and xi is set to match.
  static Vec3 evaluate(Vec3& xi, const Vec3& vt, double dt, double normal_force,
                       double contact_radius, double shear_modulus, double friction,
                       double damping_ratio, double effective_mass) noexcept {
    const double kt = 8.0 * shear_modulus * contact_radius;
    xi += vt * dt;
    const Vec3 spring = -kt * xi;
    const Vec3 f = spring - damping_ratio * std::sqrt(effective_mass * kt) * vt;
    const double limit = friction * normal_force;
    const double f2 = f.squaredNorm();
    if (f2 <= limit * limit) return f;
    const double s2 = spring.squaredNorm();
    if (s2 == 0.0 || kt == 0.0) {
      xi.setZero();
      return f2 > 0.0 ? Vec3(f * (limit / std::sqrt(f2))) : Vec3(Vec3::Zero());
    }
    const Vec3 capped = spring * (limit / std::sqrt(s2));
    xi = -capped / kt;
    return capped;
  }
};

}  // namespace sdem
