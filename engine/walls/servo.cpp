#include "engine/walls/servo.hpp"

#include <algorithm>

namespace sdem {

double servo_fraction(double relaxation, double gain_scale) { return std::min(1.0, relaxation * gain_scale); }

double servo_wall_velocity(const Wall& wall, double stress, double area, double stiffness, double damping, double dt,
                           double gain_scale) {
  const double error = wall.target_stress - stress;  // > 0: push inwards
  const double inward_prev = wall.normal_sign * wall.velocity;
  double inward;
  if (stiffness > 0.0)
    inward = (servo_fraction(wall.relaxation, gain_scale) * error * area + damping * inward_prev) /
             (stiffness * dt + damping);
  else
    inward = error > 0.0 ? wall.max_speed : -wall.max_speed;
  inward = std::clamp(inward, -wall.max_speed, wall.max_speed);
  return wall.normal_sign * inward;
}

double servo_cell_rate(const CellServo& servo, double stress, double rate, double stiffness, double damping, double dt,
                       double gain_scale) {
  const double error = servo.target_stress - stress;  // > 0: compress (negative rate)
  double next;
  if (stiffness > 0.0)
    next = (damping * rate - servo_fraction(servo.relaxation, gain_scale) * error) / (stiffness * dt + damping);
  else
    next = error > 0.0 ? -servo.max_strain_rate : servo.max_strain_rate;
  return std::clamp(next, -servo.max_strain_rate, servo.max_strain_rate);
}

}  // namespace sdem
