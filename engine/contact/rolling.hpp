#pragma once
/// Optional rolling resistance (elastic-plastic spring, Ai et al. 2011 type C without viscosity).
#include "engine/core/simd.hpp"

#include <string_view>

namespace sdem {

struct NoRolling {
  static constexpr std::string_view kName = "none";
  static constexpr bool kHasHistory = false;
};

/// Rolling torque M = -k_r theta_r with k_r = 2.25 k_n mu_r^2 R*^2, capped at mu_r R* F_n.
/// theta_r [rad] accumulates the relative rolling rotation (omega_a - omega_b) projected on the
/// tangent plane; it is rotated into the tangent plane like the tangential spring.
struct SpringRolling {
  static constexpr std::string_view kName = "spring";
  static constexpr bool kHasHistory = true;

  /// Returns the rolling torque on the first body [N m] (the second gets its negative).
  template <class T>
  SDEM_ALWAYS_INLINE static V3<T> evaluate(V3<T>& theta, const V3<T>& omega_rel_t, double dt, const T& normal_force,
                                           const T& normal_stiffness, const T& effective_radius,
                                           const T& rolling_friction) noexcept {
    const T kr = 2.25 * normal_stiffness * rolling_friction * rolling_friction * effective_radius * effective_radius;
    theta += omega_rel_t * constant<T>(dt);
    const V3<T> m = -(kr * theta);
    const T limit = rolling_friction * effective_radius * normal_force;
    const T m2 = m.squared_norm();
    const auto over = m2 > limit * limit;
    const T one = constant<T>(1.0);
    const V3<T> capped = m * (limit / vsqrt(select(m2 > 0.0, m2, one)));
    theta = select(over, select(kr > 0.0, -(capped * (one / select(kr > 0.0, kr, one))), V3<T>::zero()), theta);
    return select(over, capped, m);
  }
};

}  // namespace sdem
