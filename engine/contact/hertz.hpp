#pragma once
/// Hertz normal law between smooth elastic spheres.
#include "engine/contact/normal.hpp"
#include "engine/core/material.hpp"
#include "engine/core/simd.hpp"

#include <string_view>

namespace sdem {

struct HertzNormal {
  static constexpr std::string_view kName = "hertz";
  /// The force loop needs no roughness for this law (no sigma, mu or reach per contact).
  static constexpr bool kUsesRoughness = false;

  /// Nothing to bind to the materials.
  void prepare(const PairTable&) noexcept {}

  /// A smooth contact acts only while the spheres overlap.
  double reach(double /*roughness*/) const noexcept { return 0.0; }

  /// F = 4/3 E* sqrt(R*) delta^(3/2) (eq. 28), k = dF/d(delta) = 2 E* a, a = sqrt(R* delta).
  template <class T>
  NormalResultT<T> evaluate(const NormalKinematicsT<T>& k) const noexcept {
    const auto touching = k.overlap > 0.0;
    const T delta = select(touching, k.overlap, constant<T>(0.0));
    const T a = vsqrt(k.effective_radius * delta);
    return {4.0 / 3.0 * k.effective_modulus * a * delta, 2.0 * k.effective_modulus * a, a,
            select(touching, constant<T>(1.0), constant<T>(0.0))};
  }
};

}  // namespace sdem
