#pragma once
/// The per-contact force computation shared by sphere-sphere and sphere-wall contacts: normal law,
/// Hertz-consistent viscous damping, Mindlin tangential spring, optional rolling resistance.
/// Internal to the force loops; templated on the laws (no virtual call) and on the number type T
/// (one contact, or simd::kLanes contacts at once).
#include "engine/contact/normal.hpp"
#include "engine/contact/rolling.hpp"
#include "engine/contact/tangential.hpp"
#include "engine/core/simd.hpp"

namespace sdem::detail {

/// Material constants of a contact (from the PairTable).
template <class T>
struct PairParams {
  T effective_modulus;        ///< E* [Pa]
  T effective_shear_modulus;  ///< G* [Pa]
  T friction;                 ///< [-]
  T damping_ratio;            ///< a_d [-]
  T rolling_friction;         ///< [-]
};

/// One contact's motion and geometry.
template <class T>
struct ContactMotion {
  V3<T> normal;            ///< unit normal from the second body to the first
  V3<T> surface_velocity;  ///< of the first body's surface relative to the second's at the contact [m/s]
  V3<T> spin;              ///< omega_first - omega_second [rad/s]
  T effective_mass;        ///< m* [kg]
};

/// The history a contact carries from step to step (updated in place).
template <class T>
struct ContactHistory {
  V3<T> spring;        ///< elastic tangential force F_s [N] (MindlinTangential)
  T spring_stiffness;  ///< k_t of the last step [N/m]
  V3<T> rolling;       ///< relative rolling rotation [rad] (SpringRolling)
};

template <class T>
struct Resolved {
  V3<T> force;           ///< total force on the first body [N]
  V3<T> tangential;      ///< its tangential part [N]
  V3<T> rolling_torque;  ///< rolling torque on the first body [N m]
  T normal_force;        ///< normal force incl. damping, >= 0 [N]
  T stiffness;           ///< dF/d(delta), 0 out of reach [N/m]
  T damping;             ///< viscous coefficient gamma = a_d sqrt(m* k), 0 out of reach [N s/m]
  T regime;              ///< ContactCase as a number
};

/// Branch-free: a contact outside the law's reach (regime none) yields zeros and resets its history.
/// `nr` is the normal law's answer for `kin` (the pair loop evaluates the law before it loads the
/// motion, so that fewer vectors are live across the law's arithmetic).
template <class Rolling, class T>
SDEM_ALWAYS_INLINE Resolved<T> resolve_with(const NormalResultT<T>& nr, const NormalKinematicsT<T>& kin,
                                            const ContactMotion<T>& m, const PairParams<T>& pp, double dt,
                                            ContactHistory<T>& h) noexcept {
  const T zero = constant<T>(0.0);
  const auto on = nr.regime > 0.5;
  const V3<T>& n = m.normal;
  const T vn = m.surface_velocity.dot(n);
  const V3<T> vt = m.surface_velocity - n * vn;
  const T gamma = pp.damping_ratio * vsqrt(m.effective_mass * nr.stiffness);
  T fn = nr.force - gamma * vn;
  fn = select(on & (fn > 0.0), fn, zero);  // no attraction: damping cannot pull the bodies together
  h.spring = rotate_into_plane(h.spring, n);
  V3<T> ft = MindlinTangential::evaluate(h.spring, h.spring_stiffness, vt, dt, fn, nr.contact_radius,
                                         pp.effective_shear_modulus, pp.friction, pp.damping_ratio, m.effective_mass);
  ft = select(on, ft, V3<T>::zero());
  h.spring = select(on, h.spring, V3<T>::zero());
  h.spring_stiffness = select(on, h.spring_stiffness, zero);
  V3<T> mr = V3<T>::zero();
  if constexpr (Rolling::kHasHistory) {
    h.rolling = rotate_into_plane(h.rolling, n);
    const V3<T> wt = m.spin - n * n.dot(m.spin);
    mr = SpringRolling::evaluate(h.rolling, wt, dt, fn, nr.stiffness, kin.effective_radius, pp.rolling_friction);
    mr = select(on, mr, V3<T>::zero());
    h.rolling = select(on, h.rolling, V3<T>::zero());
  }
  return {n * fn + ft, ft, mr, fn, select(on, nr.stiffness, zero), select(on, gamma, zero), nr.regime};
}

/// The same, evaluating the normal law first.
template <class Normal, class Rolling, class T>
SDEM_ALWAYS_INLINE Resolved<T> resolve(const Normal& law, const NormalKinematicsT<T>& kin, const ContactMotion<T>& m,
                                       const PairParams<T>& pp, double dt, ContactHistory<T>& h) noexcept {
  return resolve_with<Rolling, T>(law.evaluate(kin), kin, m, pp, dt, h);
}

}  // namespace sdem::detail
