#pragma once
/// Hertz normal law between smooth elastic spheres.
#include "engine/contact/normal.hpp"
#include "engine/core/simd.hpp"

#include <array>
#include <string>
#include <string_view>

namespace sdem {

struct HertzNormal {
  /// No parameters: E* comes from the materials.
  struct Params {
    template <class Self, class V>
    static void for_each_parameter(Self&, V&&) {}
    friend bool operator==(const Params&, const Params&) = default;
  };
  static constexpr std::string_view kName = "hertz";
  static constexpr bool kUsesRoughness = false;  ///< no sigma per contact
  static constexpr int kPairTerms = 0;

  HertzNormal() = default;
  explicit HertzNormal(const Params&) {}
  Params params() const noexcept { return {}; }
  static void validate(const Params&, const std::string&) noexcept {}

  /// A smooth contact acts only while the spheres overlap.
  template <class T>
  T reach(const T& /*roughness*/) const noexcept {
    return constant<T>(0.0);
  }
  void check_pair(const PairGeometry&) const noexcept {}
  std::array<double, kMaxPairTerms> pair_terms(const PairGeometry&) const noexcept { return {}; }

  /// F = 4/3 E* sqrt(R*) delta^(3/2) (eq. 28), k = dF/d(delta) = 2 E* a, a = sqrt(R* delta).
  template <class T>
  static NormalResultT<T> evaluate(const NormalKinematicsT<T>& k) noexcept {
    const auto touching = k.overlap > 0.0;
    const T delta = select(touching, k.overlap, constant<T>(0.0));
    const T a = vsqrt(k.effective_radius * delta);
    return {4.0 / 3.0 * k.effective_modulus * a * delta, 2.0 * k.effective_modulus * a, a,
            select(touching, constant<T>(1.0), constant<T>(0.0))};
  }
};

}  // namespace sdem
static_assert(sdem::NormalLawType<sdem::HertzNormal>);
