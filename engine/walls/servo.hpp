#pragma once
/// Servo control laws (docs/PHYSICS.md, "Walls"): from the stress error and the
/// contacts' response to the next velocity or strain rate. Pure functions; the orchestrator sums
/// the response of the contacts and applies the answer.
///
/// The controller predicts the stress change of the next step from the contacts' elastic
/// stiffness k and viscous coefficient gamma: moving at v instead of v_prev changes the force by
/// k dt v + gamma (v - v_prev). It picks the v that removes the fraction `relaxation` of the stress
/// error, within the speed limit. Without the gamma term a servo on viscously damped contacts
/// chatters between +-max_speed.
///
/// The fraction is per unit of time, not per step: `relaxation` is removed in each reference step
/// kServoReferenceSafety x the stable time-step estimate, so a step of dt removes
/// min(1, relaxation x dt / reference) (`gain_scale` = dt / reference). The servo's time constant
/// then does not grow with the time-step safety factor, nor does the steady lag of a wall that must
/// follow a moving specimen (docs/PHYSICS.md, "Walls").
#include "engine/boundary/domain.hpp"
#include "engine/walls/wall.hpp"

namespace sdem {

/// The time-step safety factor at which a servo removes `relaxation` of its error per step [-].
constexpr double kServoReferenceSafety = 0.2;

/// The fraction of the stress error a step removes: relaxation x gain_scale, at most 1 [-].
double servo_fraction(double relaxation, double gain_scale);

/// Velocity of a stress-controlled wall along +e_axis [m/s]: `stress` its current normal stress
/// [Pa] (compression +) over `area` [m^2]; `stiffness` [N/m] and `damping` [N s/m] the sums over
/// its active contacts; dt [s]; gain_scale = dt / the reference step [-].
double servo_wall_velocity(const Wall& wall, double stress, double area, double stiffness, double damping, double dt,
                           double gain_scale = 1.0);

/// Strain rate of a stress-controlled periodic axis [1/s]: `stress` the current sigma_kk [Pa],
/// `rate` the current rate [1/s], `stiffness` [Pa] and `damping` [Pa s] the response of sigma_kk
/// to the axis' strain and strain rate (measure/measure.hpp, cell_axis_response); dt [s];
/// gain_scale = dt / the reference step [-].
double servo_cell_rate(const CellServo& servo, double stress, double rate, double stiffness, double damping, double dt,
                       double gain_scale = 1.0);

}  // namespace sdem
