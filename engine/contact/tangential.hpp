#pragma once
/// Mindlin tangential spring (incremental, with history), Coulomb limit, and the tangent-plane rotation.
#include "engine/core/simd.hpp"
#include "engine/core/types.hpp"

namespace sdem {

/// Rotates a history vector into the tangent plane of the current normal n (unit), keeping its
/// length: the spring neither grows nor shrinks when the contact rolls (docs/PHYSICS.md). A vector
/// along n (no tangential part) becomes zero.
template <class T>
SDEM_ALWAYS_INLINE V3<T> rotate_into_plane(const V3<T>& h, const V3<T>& n) noexcept {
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

/// Mindlin's no-slip tangential stiffness k_t = 8 G* a (a: the radius of the Hertz contact that
/// carries the same normal force) in incremental form, with a viscous part and a Coulomb cap
/// (Thornton, Cummins & Cleary 2011, 2013; docs/PHYSICS.md, "Tangential law"). The history is the
/// elastic tangential force F_s [N] and the stiffness k_t of the last step [N/m]:
///   F_s <- F_s min(1, k_t / k_t,prev)   rescaled when k_t falls (normal unloading), never grown;
///   F_s <- F_s - k_t v_t dt              dF_s = -k_t dxi: a change of k_t acts on new displacement only.
/// A total form F = -k_t(delta) xi would jump with k_t at fixed xi and can return more energy over
/// a normal-tangential cycle than it took; this form cannot (tests/engine/test_tangential.cpp).
struct MindlinTangential {
  /// Advances the spring by v_t dt and returns the tangential force on the first body [N]. When
  /// |F_t| would exceed friction x normal_force the contact slides: the spring force is scaled to
  /// the limit and the damping part dropped (with no spring force yet, the damping force is
  /// capped and F_s stays zero).
  template <class T>
  SDEM_ALWAYS_INLINE static V3<T> evaluate(V3<T>& spring, T& stiffness_prev, const V3<T>& vt, double dt,
                                           const T& normal_force, const T& contact_radius, const T& shear_modulus,
                                           const T& friction, const T& damping_ratio,
                                           const T& effective_mass) noexcept {
    const T kt = 8.0 * shear_modulus * contact_radius;
    const T one = constant<T>(1.0);
    const T ratio = select(kt < stiffness_prev, kt / select(stiffness_prev > 0.0, stiffness_prev, one), one);
    spring = spring * ratio - (kt * constant<T>(dt)) * vt;
    stiffness_prev = kt;
    const V3<T> f = spring - (damping_ratio * vsqrt(effective_mass * kt)) * vt;
    const T limit = friction * normal_force;
    const T f2 = f.squared_norm();
    const T s2 = spring.squared_norm();
    const auto slides = f2 > limit * limit;
    // Most contacts of a packing stick: the sliding branch (two divisions, two square roots) is
    // skipped when no lane slides. It would be discarded by the selects below: same bits.
    if (!any(slides)) return f;
    const auto with_spring = (s2 > 0.0) & (kt > 0.0);
    const T scale_s = limit / vsqrt(select(s2 > 0.0, s2, one));
    const T scale_f = limit / vsqrt(select(f2 > 0.0, f2, one));
    const V3<T> sliding = select(with_spring, spring * scale_s, f * scale_f);
    spring = select(slides, select(with_spring, sliding, V3<T>::zero()), spring);
    return select(slides, sliding, f);
  }
};

}  // namespace sdem
