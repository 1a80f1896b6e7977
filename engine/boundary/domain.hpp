#pragma once
/// The simulation domain: an orthorhombic cell, periodic along any subset of x, y, z, whose
/// periodic lengths may change with time by a homogeneous (diagonal) strain rate.
#include "engine/core/types.hpp"

#include <array>
#include <cmath>

namespace sdem {

struct Domain {
  Vec3 lo = Vec3::Zero();           ///< lower corner of the periodic cell [m]
  Vec3 length = Vec3::Ones();       ///< cell lengths; used on periodic axes only [m]
  std::array<bool, 3> periodic{};   ///< periodic along x, y, z
  Vec3 strain_rate = Vec3::Zero();  ///< d(ln L)/dt of each periodic axis [1/s]

  bool any_periodic() const noexcept { return periodic[0] || periodic[1] || periodic[2]; }

  /// The minimum-image form of a separation vector d [m].
  Vec3 minimum_image(Vec3 d) const noexcept {
    for (int k = 0; k < 3; ++k) {
      if (periodic[k]) d[k] -= length[k] * std::nearbyint(d[k] / length[k]);
    }
    return d;
  }

  /// Maps a position into [lo, lo + L) on periodic axes.
  void wrap(Vec3& x) const noexcept {
    for (int k = 0; k < 3; ++k) {
      if (!periodic[k]) continue;
      double u = x[k] - lo[k];
      u -= length[k] * std::floor(u / length[k]);
      if (u >= length[k]) u -= length[k];  // floor of a tiny negative u rounds up to L
      x[k] = lo[k] + u;
    }
  }
};

/// Stress control of one periodic axis: the cell length follows a servo on the axial stress.
struct CellServo {
  bool active = false;
  double target_stress = 0.0;    ///< sigma_kk target, compression positive [Pa]
  double max_strain_rate = 1.0;  ///< |d(ln L)/dt| limit [1/s]
  double relaxation = 0.5;       ///< fraction of the stress error corrected per reference step (walls/servo.hpp) [-]
};

}  // namespace sdem
