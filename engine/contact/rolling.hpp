#pragma once
/// Optional rolling resistance (elastic-plastic spring, Ai et al. 2011 type C without viscosity).
#include "engine/core/types.hpp"

#include <cmath>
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

  /// Returns the rolling torque on the first sphere [N m] (the second gets its negative).
  static Vec3 evaluate(Vec3& theta, const Vec3& omega_rel_t, double dt, double normal_force,
                       double normal_stiffness, double effective_radius,
                       double rolling_friction) noexcept {
    if (rolling_friction == 0.0) return Vec3::Zero();
    const double kr =
        2.25 * normal_stiffness * rolling_friction * rolling_friction * effective_radius *
        effective_radius;
    theta += omega_rel_t * dt;
    Vec3 m = -kr * theta;
    const double limit = rolling_friction * effective_radius * normal_force;
    const double m2 = m.squaredNorm();
    if (m2 > limit * limit) {
      m *= limit / std::sqrt(m2);
      theta = kr > 0.0 ? Vec3(-m / kr) : Vec3(Vec3::Zero());
    }
    return m;
  }
};

}  // namespace sdem
