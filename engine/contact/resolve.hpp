#pragma once
/// The per-contact force computation shared by sphere-sphere and sphere-wall contacts: normal law,
/// Hertz-consistent viscous damping, Mindlin tangential spring, optional rolling resistance.
/// Internal to the engine's force loops; templated so that no call is virtual.
#include "engine/contact/contact_model.hpp"
#include "engine/contact/normal.hpp"
#include "engine/contact/tangential.hpp"
#include "engine/core/material.hpp"
#include "engine/core/types.hpp"

#include <cmath>

namespace sdem::detail {

struct Resolved {
  Vec3 force;           ///< total force on the first body [N]
  Vec3 tangential;      ///< its tangential part [N]
  Vec3 rolling_torque;  ///< rolling torque on the first body [N m]
  double normal_force;  ///< normal force incl. damping, >= 0 [N]
  double stiffness;     ///< dF/d(delta) [N/m]
  ContactCase regime;
};

/// n: unit normal from the second body to the first; vc: velocity of the first body's surface
/// relative to the second's at the contact point; wrel: omega_first - omega_second.
template <class Normal, class Rolling>
inline Resolved resolve(const Normal& law, const Vec3& n, double overlap, const Vec3& vc,
                        const Vec3& wrel, double reff, double meff, double sigma, double mu,
                        const PairProperties& pp, double dt, Vec3& xi, Vec3* theta) noexcept {
  const NormalResult nr = law.evaluate({overlap, reff, pp.effective_modulus, sigma, mu});
  if (nr.regime == ContactCase::none) {
    xi.setZero();
    if constexpr (Rolling::kHasHistory) theta->setZero();
    return {Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), 0.0, 0.0, ContactCase::none};
  }
  const double vn = vc.dot(n);
  const Vec3 vt = vc - vn * n;
  double fn = nr.force - pp.damping_ratio * std::sqrt(meff * nr.stiffness) * vn;
  if (fn < 0.0) fn = 0.0;  // no attraction: damping cannot pull the spheres together
  rotate_into_plane(xi, n);
  const Vec3 ft =
      MindlinTangential::evaluate(xi, vt, dt, fn, nr.contact_radius, pp.effective_shear_modulus,
                                  pp.friction, pp.damping_ratio, meff);
  Vec3 mr = Vec3::Zero();
  if constexpr (Rolling::kHasHistory) {
    rotate_into_plane(*theta, n);
    const Vec3 wt = wrel - n * n.dot(wrel);
    mr = SpringRolling::evaluate(*theta, wt, dt, fn, nr.stiffness, reff, pp.rolling_friction);
  }
  return {fn * n + ft, ft, mr, fn, nr.stiffness, nr.regime};
}

}  // namespace sdem::detail
