#pragma once
/// The per-contact force computation shared by sphere-sphere and sphere-wall contacts: normal law,
/// Hertz-consistent viscous damping, Mindlin tangential spring, optional rolling resistance.
/// Internal to the engine's force loops; templated on the laws (no virtual call) and on the
/// number type T (one contact, or simd::kLanes contacts at once).
#include "engine/contact/contact_model.hpp"
#include "engine/contact/normal.hpp"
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

template <class T>
struct Resolved {
  V3<T> force;           ///< total force on the first body [N]
  V3<T> tangential;      ///< its tangential part [N]
  V3<T> rolling_torque;  ///< rolling torque on the first body [N m]
  T normal_force;        ///< normal force incl. damping, >= 0 [N]
  T stiffness;           ///< dF/d(delta), 0 out of reach [N/m]
  T regime;              ///< ContactCase as a number
};

/// n: unit normal from the second body to the first; vc: velocity of the first body's surface
/// relative to the second's at the contact point; wrel: omega_first - omega_second; spring and
/// spring_stiffness: the tangential history (MindlinTangential). Branch-free: a contact outside
/// the law's reach yields zeros and resets its history.
template <class Normal, class Rolling, class T>
inline Resolved<T> resolve(const Normal& law, const V3<T>& n, const T& overlap, const V3<T>& vc,
                           const V3<T>& wrel, const T& reff, const T& meff, const T& sigma,
                           const T& mu, const PairParams<T>& pp, double dt, V3<T>& spring, T& spring_stiffness,
                           V3<T>& theta, const T& inv_sigma = T{}, const T& sigma_stiffness = T{},
                           bool cached_terms = false, bool all_rough = false) noexcept {
  const NormalResultT<T> nr = law.evaluate(NormalKinematicsT<T>{overlap, reff, pp.effective_modulus, sigma, mu,
                                                                inv_sigma, sigma_stiffness, cached_terms, all_rough});
  const T zero = constant<T>(0.0);
  const auto on = nr.regime > 0.5;
  const T vn = vc.dot(n);
  const V3<T> vt = vc - n * vn;
  T fn = nr.force - pp.damping_ratio * vsqrt(meff * nr.stiffness) * vn;
  fn = select(on & (fn > 0.0), fn, zero);  // no attraction: damping cannot pull the bodies together
  spring = rotate_into_plane(spring, n);
  V3<T> ft = MindlinTangential::evaluate(spring, spring_stiffness, vt, dt, fn, nr.contact_radius,
                                         pp.effective_shear_modulus, pp.friction, pp.damping_ratio, meff);
  ft = select(on, ft, V3<T>::zero());
  spring = select(on, spring, V3<T>::zero());
  spring_stiffness = select(on, spring_stiffness, zero);
  V3<T> mr = V3<T>::zero();
  if constexpr (Rolling::kHasHistory) {
    theta = rotate_into_plane(theta, n);
    const V3<T> wt = wrel - n * n.dot(wrel);
    mr = SpringRolling::evaluate(theta, wt, dt, fn, nr.stiffness, reff, pp.rolling_friction);
    mr = select(on, mr, V3<T>::zero());
    theta = select(on, theta, V3<T>::zero());
  }
  return {n * fn + ft, ft, mr, fn, select(on, nr.stiffness, zero), nr.regime};
}

}  // namespace sdem::detail
