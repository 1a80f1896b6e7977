#pragma once
/// Hertz normal law between smooth elastic spheres.
#include "engine/contact/normal.hpp"

#include <cmath>
#include <string_view>

namespace sdem {

struct HertzNormal {
  static constexpr std::string_view kName = "hertz";

  /// A smooth contact acts only while the spheres overlap.
  double reach(double /*roughness*/) const noexcept { return 0.0; }

  /// F = 4/3 E* sqrt(R*) delta^(3/2) (eq. 28), k = 2 E* a, a = sqrt(R* delta).
  NormalResult evaluate(const NormalKinematics& k) const noexcept {
    if (!(k.overlap > 0.0)) return {0.0, 0.0, 0.0, ContactCase::none};
    const double a = std::sqrt(k.effective_radius * k.overlap);
    return {4.0 / 3.0 * k.effective_modulus * a * k.overlap, 2.0 * k.effective_modulus * a, a,
            ContactCase::I};
  }
};

}  // namespace sdem
