#pragma once
/// What every normal contact law takes and returns. Laws are templates on the number type T
/// (double, or simd::Real for several contacts at once; see core/simd.hpp).
#include <cstdint>

namespace sdem {

/// The regime of a contact (eq. 43): smooth contacts count as case I.
enum class ContactCase : std::uint8_t {
  none = 0,  ///< outside the law's reach, no force
  I = 1,     ///< delta >= sigma
  II = 2,    ///< 0 < delta < sigma
  III = 3,   ///< -3 sigma < delta <= 0 (across a gap)
};

/// Geometry and material of one contact as a normal law sees it.
template <class T>
struct NormalKinematicsT {
  T overlap;            ///< delta = r_a + r_b - |x_a - x_b| [m]; negative for a gap
  T effective_radius;   ///< R* [m] (a wall counts as infinite radius)
  T effective_modulus;  ///< E* [Pa]
  T roughness;          ///< sigma of the pair, eq. 8 [m]
  T mu;                 ///< roughness parameter mu of the pair, eq. 18 [-]
  // Optional per-pair terms a law may cache when the pair enters the Verlet list (0 = not
  // given: the law computes them). The rough-gw law: 1 / sigma [1/m] and 4/3 E* sqrt(R* sigma)
  // [N/m], which depend only on the pair.
  T inv_roughness = T{};
  T sigma_stiffness = T{};
  bool cached_terms = false;  ///< inv_roughness and sigma_stiffness are given (every lane)
  bool all_rough = false;     ///< every lane has roughness > 0 (no smooth pair in the list)
};

/// The normal law's answer: the elastic force and what damping and friction need.
template <class T>
struct NormalResultT {
  T force;           ///< elastic normal force, repulsive positive [N]
  T stiffness;       ///< dF/d(delta) [N/m]
  T contact_radius;  ///< a of the Hertz contact that carries the same force [m]
  T regime;          ///< ContactCase as a number (0 none, 1 I, 2 II, 3 III)
};

using NormalKinematics = NormalKinematicsT<double>;
using NormalResult = NormalResultT<double>;

inline ContactCase to_case(double regime) noexcept {
  return static_cast<ContactCase>(static_cast<int>(regime));
}

}  // namespace sdem
