#pragma once
/// The interface every normal contact law implements (checked by the NormalLawType concept
/// below): what it takes and returns. Laws are value types: their parameters in, their derived
/// constants computed once at construction, then only const evaluation. They are templates on the
/// number type T (double, or simd::Real for several contacts at once; see core/simd.hpp) and use
/// only IEEE-exact operations, so a contact gets the same bits on either path.
#include "engine/core/simd.hpp"

#include <array>
#include <concepts>
#include <cstdint>
#include <string>
#include <string_view>

namespace sdem {

/// The regime of a contact (eq. 43): smooth contacts count as case I.
enum class ContactCase : std::uint8_t {
  none = 0,  ///< outside the law's reach, no force
  I = 1,     ///< delta >= sigma
  II = 2,    ///< 0 < delta < sigma
  III = 3,   ///< -3 sigma < delta <= 0 (across a gap)
};

/// At most this many per-pair terms a law caches when a pair enters the Verlet list.
inline constexpr int kMaxPairTerms = 2;

/// What a law knows of a pair before any overlap: its combined roughness, R* and E*.
struct PairGeometry {
  double roughness;          ///< sigma of the pair, eq. 8 [m]
  double effective_radius;   ///< R* [m] (a wall counts as infinite radius)
  double effective_modulus;  ///< E* [Pa]
};

/// Geometry and material of one contact as a normal law sees it.
template <class T>
struct NormalKinematicsT {
  T overlap;            ///< delta = r_a + r_b - |x_a - x_b| [m]; negative for a gap
  T effective_radius;   ///< R* [m]
  T effective_modulus;  ///< E* [Pa]
  T half_compliance;    ///< 1 / (2 E*) [1/Pa], computed once per material pair (no division per contact)
  T roughness;          ///< sigma of the pair, eq. 8 [m]
  /// The law's own per-pair terms (Law::pair_terms), which depend only on the pair.
  std::array<T, kMaxPairTerms> terms{};
  bool all_rough = false;  ///< every lane has roughness > 0 (no smooth pair in the list)
};

/// The normal law's answer: the elastic force and what damping and friction need.
template <class T>
struct NormalResultT {
  T force;           ///< elastic normal force, repulsive positive [N]
  T stiffness;       ///< dF/d(delta) [N/m]
  T contact_radius;  ///< a of the Hertz contact with this stiffness, k = 2 E* a [m]
  T regime;          ///< ContactCase as a number (0 none, 1 I, 2 II, 3 III)
};

using NormalKinematics = NormalKinematicsT<double>;
using NormalResult = NormalResultT<double>;

inline ContactCase to_case(double regime) noexcept { return static_cast<ContactCase>(static_cast<int>(regime)); }

/// A normal contact law:
///   Params                 its parameters (plain data; `Law(Params)` validates and builds it),
///                          named by Params::for_each_parameter (engine/core/parameter.hpp)
///   validate(params, where) the same checks without building (InputError naming where/field)
///   kName                  the name studies and the command line use
///   kUsesRoughness         whether the force loop must give it sigma per pair
///   kPairTerms             how many per-pair terms it caches (<= kMaxPairTerms)
///   reach(sigma)           the gap [m] at which it starts to act (0: only when touching)
///   check_pair(geometry)   refuses a pair it cannot describe (InputError with the fix)
///   pair_terms(geometry)   its per-pair terms, computed at each neighbour rebuild
///   evaluate(kinematics)   force, stiffness, contact radius and regime, for double and simd::Real
template <class L>
concept NormalLawType = std::copy_constructible<L> && std::constructible_from<L, typename L::Params> &&
    requires(const L& law, const PairGeometry& g, const NormalKinematicsT<double>& k1,
             const NormalKinematicsT<simd::Real>& k4, double sigma, simd::Real sigma4) {
  { L::kName } -> std::convertible_to<std::string_view>;
  { L::kUsesRoughness } -> std::convertible_to<bool>;
  requires L::kPairTerms >= 0 && L::kPairTerms <= kMaxPairTerms;
  { law.params() } -> std::convertible_to<typename L::Params>;
  L::validate(law.params(), std::string());
  { law.reach(sigma) } -> std::same_as<double>;
  { law.reach(sigma4) } -> std::same_as<simd::Real>;
  law.check_pair(g);
  { law.pair_terms(g) } -> std::same_as<std::array<double, kMaxPairTerms>>;
  { law.evaluate(k1) } -> std::same_as<NormalResultT<double>>;
  { law.evaluate(k4) } -> std::same_as<NormalResultT<simd::Real>>;
};

/// The kinematics of a single contact, with the law's pair terms filled in (outside the force
/// loop: the command line, tests, servos and measurements).
template <class Law>
inline NormalKinematics kinematics(const Law& law, const PairGeometry& g, double overlap) {
  return {overlap,     g.effective_radius, g.effective_modulus, 0.5 / g.effective_modulus,
          g.roughness, law.pair_terms(g),  g.roughness > 0.0};
}

}  // namespace sdem
