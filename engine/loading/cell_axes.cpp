#include "engine/loading/cell_axes.hpp"

#include "engine/measure/measure.hpp"

#include <cmath>

namespace sdem {

double CellAxes::length(int q) const {
  if (!walled(q)) return sim_->domain().length[q];
  const std::vector<Wall>& w = sim_->walls();
  return w[hi_[q]].position - w[lo_[q]].position;
}

double CellAxes::rate(int q) const {
  if (!walled(q)) return std::abs(sim_->domain().strain_rate[q]);
  const std::vector<Wall>& w = sim_->walls();
  return std::abs(w[hi_[q]].velocity - w[lo_[q]].velocity) / length(q);
}

void CellAxes::drive(int q, double strain_rate, bool true_rate, double reference_length) {
  // The true rate: d ln L / dt = -rate (walls at speeds proportional to the current length); the
  // nominal rate: a constant speed, rate x the reference length.
  const double now = length(q);
  if (!walled(q)) {
    sim_->cell_servo()[q].active = false;
    Vec3 r = sim_->domain().strain_rate;
    r[q] = true_rate ? -strain_rate : -strain_rate * reference_length / now;
    sim_->set_strain_rate(r);
    return;
  }
  const double speed = 0.5 * strain_rate * (true_rate ? now : reference_length);  // each wall: half the relative speed
  Wall& lo = sim_->walls()[lo_[q]];
  Wall& hi = sim_->walls()[hi_[q]];
  lo.control = hi.control = WallControl::velocity;
  lo.velocity = +speed;
  hi.velocity = -speed;
}

void CellAxes::servo(int q, double target, double max_rate, double relaxation) {
  if (!walled(q)) {
    CellServo& s = sim_->cell_servo()[q];
    s.active = true;
    s.target_stress = target;
    s.max_strain_rate = max_rate;
    s.relaxation = relaxation;
    return;
  }
  for (int w : {lo_[q], hi_[q]}) {
    Wall& wall = sim_->walls()[w];
    wall.control = WallControl::stress;
    wall.target_stress = target;
    wall.max_speed = 0.5 * max_rate * length(q);
    wall.relaxation = relaxation;
  }
}

void CellAxes::hold(int q) {
  if (!walled(q)) {
    sim_->cell_servo()[q].active = false;
    Vec3 rate = sim_->domain().strain_rate;
    rate[q] = 0.0;
    sim_->set_strain_rate(rate);
    return;
  }
  for (int w : {lo_[q], hi_[q]}) {
    Wall& wall = sim_->walls()[w];
    wall.control = WallControl::velocity;
    wall.velocity = 0.0;
  }
}

double CellAxes::stress(int q) const {
  if (!walled(q)) return contact_stress(sim_->state())(q, q);
  return 0.5 * (wall_stress(sim_->state(), lo_[q]) + wall_stress(sim_->state(), hi_[q]));
}

}  // namespace sdem
