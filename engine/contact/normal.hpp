#pragma once
/// What every normal contact law takes and returns.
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
struct NormalKinematics {
  double overlap;            ///< delta = r_a + r_b - |x_a - x_b| [m]; negative for a gap
  double effective_radius;   ///< R* [m] (a wall counts as infinite radius)
  double effective_modulus;  ///< E* [Pa]
  double roughness;          ///< sigma of the pair, eq. 8 [m]
  double mu;                 ///< roughness parameter mu of the pair, eq. 18 [-]
};

/// The normal law's answer: the elastic force and what damping and friction need.
struct NormalResult {
  double force;           ///< elastic normal force, repulsive positive [N]
  double stiffness;       ///< dF/d(delta) [N/m]
  double contact_radius;  ///< a of the Hertz contact that carries the same force [m]
  ContactCase regime;     ///< which branch produced the force
};

}  // namespace sdem
