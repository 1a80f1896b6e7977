#pragma once
/// Viscous damping consistent with Hertz contacts (docs/PHYSICS.md, "Damping").
///
/// The damping force of a contact is gamma v with gamma = a_d sqrt(m* k), k the current tangent
/// stiffness dF/d(delta) of the contact (2 E* a for Hertz). For a Hertz contact this is Tsuji's
/// form (gamma proportional to delta^(1/4)), for which the coefficient of restitution depends on
/// a_d alone, not on the impact speed, the sizes or the modulus. The relation e(a_d) is obtained
/// here by integrating the non-dimensional collision exactly (no fitted polynomial), with the total
/// normal force clamped at zero as in the engine.

namespace sdem {

/// Coefficient of restitution [-] of a head-on Hertz collision with damping ratio a_d [-]. With
/// `clamp_attraction` (the engine's choice) the total normal force never becomes negative;
/// without it the damping may pull at the end of the contact (as in LIGGGHTS and LAMMPS).
double restitution_from_damping_ratio(double damping_ratio, bool clamp_attraction = true);

/// The damping ratio a_d [-] that gives restitution e in (0, 1] [-]; 0 for e = 1.
double damping_ratio_from_restitution(double restitution);

}  // namespace sdem
