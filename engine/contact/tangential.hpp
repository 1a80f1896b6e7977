#pragma once
/// Mindlin tangential spring with history, Coulomb limit, and the tangent-plane rotation.
#include "engine/core/simd.hpp"
#include "engine/core/types.hpp"

namespace sdem {

/// Rotates a history vector into the tangent plane of the current normal n (unit), keeping its
/// length: the spring neither grows nor shrinks when the contact rolls (docs/PHYSICS.md). A vector
/// along n (no tangential part) becomes zero.
template <class T>
inline V3<T> rotate_into_plane(const V3<T>& h, const V3<T>& n) noexcept {
  const T len2 = h.squared_norm();
  const V3<T> p = h - n * n.dot(h);
  const T proj2 = p.squared_norm();
  const auto has = proj2 > 0.0;
  const T scale = select(has, vsqrt(len2 / select(has, proj2, constant<T>(1.0))), constant<T>(0.0));
  return p * scale;
}

/// The same for Eigen vectors.
inline void rotate_into_plane(Vec3& h, const Vec3& n) noexcept {
  const V3<double> r = rotate_into_plane(V3<double>{h.x(), h.y(), h.z()}, V3<double>{n.x(), n.y(), n.z()});
  h = Vec3(r.x, r.y, r.z);
}

/// Mindlin's no-slip tangential stiffness k_t = 8 G* a with a viscous part and a Coulomb cap.
struct MindlinTangential {
  /// Advances the tangential displacement xi [m] by v_t dt and returns the tangential force on
  /// the first body [N]. When |F_t| would exceed friction x normal_force the contact slides: the
  /// spring force is scaled to the limit, the damping part is dropped and xi is set to match
  /// (with no spring yet, the damping force is capped and xi stays zero).
  template <class T>
  static V3<T> evaluate(V3<T>& xi, const V3<T>& vt, double dt, const T& normal_force,
                        const T& contact_radius, const T& shear_modulus, const T& friction,
                        const T& damping_ratio, const T& effective_mass) noexcept {
    const T kt = 8.0 * shear_modulus * contact_radius;
    xi += vt * constant<T>(dt);
    const V3<T> spring = -(kt * xi);
    const V3<T> f = spring - (damping_ratio * vsqrt(effective_mass * kt)) * vt;
    const T limit = friction * normal_force;
    const T f2 = f.squared_norm();
    const T s2 = spring.squared_norm();
    const auto slides = f2 > limit * limit;
    const auto with_spring = (s2 > 0.0) & (kt > 0.0);
    const T one = constant<T>(1.0);
    const T scale_s = limit / vsqrt(select(s2 > 0.0, s2, one));
    const T scale_f = limit / vsqrt(select(f2 > 0.0, f2, one));
    const T inv_kt = one / select(kt > 0.0, kt, one);
    const V3<T> sliding = select(with_spring, spring * scale_s, f * scale_f);
    xi = select(slides, select(with_spring, -(sliding * inv_kt), V3<T>::zero()), xi);
    return select(slides, sliding, f);
  }
};

}  // namespace sdem
