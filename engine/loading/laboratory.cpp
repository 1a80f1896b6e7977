#include "engine/loading/laboratory.hpp"

#include "engine/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace sdem {
Laboratory::Laboratory(Specimen specimen, CellKind cell, std::vector<Material> materials, Index wall_material,
                       ContactModel model, SimulationConfig config)
    : cell_(cell), base_materials_(materials) {
  const Particles& p = specimen.particles;
  double d = 0.0, rho = 0.0, vol = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    d += 2.0 * p.radius[i];
    const double v = 4.0 / 3.0 * kPi * std::pow(p.radius[i], 3);
    rho += p.mass[i];
    vol += v;
  }
  mean_diameter_ = p.size() > 0 ? d / p.size() : 0.0;
  density_ = vol > 0.0 ? rho / vol : 0.0;
  Domain domain;
  std::vector<Wall> walls;
  Wall prototype;
  prototype.material = wall_material;
  if (cell == CellKind::walls) {
    walls = box_walls(specimen.box_lo, specimen.box_hi, prototype);
    bottom_ = 4;
    top_ = 5;
  } else {
    domain.periodic = {true, true, false};
    domain.lo = specimen.box_lo;
    domain.length = specimen.box_hi - specimen.box_lo;
    Wall bottom = prototype, top = prototype;
    bottom.axis = top.axis = 2;
    bottom.normal_sign = +1;
    bottom.position = specimen.box_lo.z();
    top.normal_sign = -1;
    top.position = specimen.box_hi.z();
    walls = {bottom, top};
    bottom_ = 0;
    top_ = 1;
  }
  sim_ = std::make_unique<Simulation>(std::move(specimen.particles), domain, std::move(materials), std::move(model),
                                      config, walls);
  sim_->compute_forces();
  reset_reference();
}

void Laboratory::reset_reference() {
  const SampleBox box = sample_box(sim_->state());
  height0_ = box.length[2];
  volume0_ = box.volume();
}

Mat3 Laboratory::sample_stress() const {
  const Mat3 s = contact_stress(sim_->state());
  return 0.5 * (s + s.transpose());
}

void Laboratory::check_finite(const std::string& stage) const {
  const Particles& p = sim_->particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.position[i].allFinite() || !p.velocity[i].allFinite())
      throw RunFailure(stage + ": non-finite state of particle " + std::to_string(p.id[i]) + " at step " +
                       std::to_string(sim_->steps_done()) + " (time step too large for the contacts?)");
  }
  // Overlaps beyond kMaxOverlap of the smaller radius leave the range of any contact law.
  constexpr double kMaxOverlap = 0.25;
  const ContactSet& c = sim_->pair_contacts();
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double r = std::min(p.radius[c.first[k]], p.radius[c.second[k]]);
    if (c.overlap[k] > kMaxOverlap * r)
      throw RunFailure(stage + ": excessive overlap " + to_text(c.overlap[k] / r) +
                       " x the smaller radius between particles " + std::to_string(p.id[c.first[k]]) + " and " +
                       std::to_string(p.id[c.second[k]]) + " at step " + std::to_string(sim_->steps_done()) +
                       " (stress too high for the modulus?)");
  }
}

LabRecord Laboratory::record(const std::string& stage, double nominal_strain, double strain_rate) const {
  LabRecord r;
  r.stage = stage;
  r.stage_index = stage_index_;
  r.nominal_strain = nominal_strain;
  const SampleBox box = sample_box(sim_->state());
  r.axial_strain = -(box.length[2] - height0_) / height0_;
  r.volumetric_strain = -(box.volume() - volume0_) / volume0_;
  r.stress_walls = boundary_stress(sim_->state());
  r.stress_contacts = contact_stress(sim_->state());
  r.porosity = porosity(sim_->state());
  r.coordination = coordination(sim_->state());
  r.cases = contact_cases(sim_->state());
  r.unbalanced = unbalanced_force_ratio(sim_->state());
  r.kinetic_energy = kinetic_energy(sim_->state());
  const double p = r.stress_contacts.trace() / 3.0;
  r.inertial_number = p > 0.0 ? std::abs(strain_rate) * mean_diameter_ * std::sqrt(density_ / p) : 0.0;
  r.step = sim_->steps_done();
  r.time = sim_->time();
  return r;
}

StageSummary Laboratory::isotropic(const IsotropicSpec& spec, const RecordSink& sink) {
  if (!(spec.pressure > 0.0))
    throw InputError("stages/isotropic/pressure: must be > 0 Pa (got " + to_text(spec.pressure) + ")");
  if (!(spec.tolerance > 0.0)) throw InputError("stages/isotropic/tolerance: must be > 0");
  if (loading_started_) throw InputError("stages/isotropic: only the first stage may be isotropic");
  ++stage_index_;
  Simulation& sim = *sim_;
  if (spec.friction >= 0.0) {
    std::vector<Material> prep = base_materials_;
    const Index wall_material = sim.walls()[0].material;
    for (std::size_t m = 0; m < prep.size(); ++m)
      if (m != wall_material) prep[m].friction = spec.friction;
    sim.set_materials(prep);
  }
  sim.set_local_damping(spec.local_damping);
  const SampleBox box0 = sample_box(sim.state());
  const double size = box0.length.maxCoeff();
  const double vmax = spec.max_wall_speed > 0.0 ? spec.max_wall_speed : 1e-4 * size / sim.time_step();
  for (Wall& w : sim.walls()) {
    w.control = WallControl::stress;
    w.target_stress = spec.pressure;
    w.max_speed = vmax;
    w.relaxation = spec.relaxation;
  }
  for (int q = 0; q < 3; ++q) {
    CellServo& s = sim.cell_servo()[q];
    s.active = sim.domain().periodic[q];
    s.target_stress = spec.pressure;
    s.max_strain_rate = vmax / box0.length[q];
    s.relaxation = spec.relaxation;
  }
  StageSummary out;
  const std::uint64_t start = sim.steps_done();
  double worst = 1.0, ub = 1.0;
  bool done = false;
  while (sim.steps_done() - start < spec.max_steps) {
    sim.run(spec.check_every);
    check_finite("isotropic");  // also excessive overlaps
    // The principal stresses of the cell: its axes are the principal directions the boundaries
    // control (wall stresses; Love-Weber sigma_kk on periodic axes). The contact stress may keep
    // a small shear that normal-stress control cannot remove (docs/PHYSICS.md).
    const Mat3 sigma = sample_stress();
    worst = 0.0;
    for (int q = 0; q < 3; ++q)
      if (sim.domain().periodic[q]) worst = std::max(worst, std::abs(sigma(q, q) / spec.pressure - 1.0));
    for (std::size_t w = 0; w < sim.walls().size(); ++w)
      worst = std::max(worst, std::abs(wall_stress(sim.state(), w) / spec.pressure - 1.0));
    ub = unbalanced_force_ratio(sim.state());
    if (worst < spec.tolerance && ub < spec.unbalanced) {
      done = true;
      break;
    }
  }
  out.steps = sim.steps_done() - start;
  if (!done) {
    throw RunFailure("isotropic: not in equilibrium after " + std::to_string(out.steps) +
                     " steps (largest error of a principal stress " + to_text(100.0 * worst) +
                     " %, unbalanced force ratio " + to_text(ub) + "); raise max_steps or the wall speed limit");
  }
  // Hold the cell: walls and cell lengths fixed, friction of the test.
  for (Wall& w : sim.walls()) {
    w.control = WallControl::velocity;
    w.velocity = 0.0;
  }
  for (CellServo& s : sim.cell_servo()) s.active = false;
  sim.set_strain_rate(Vec3::Zero());
  if (spec.friction >= 0.0) sim.set_materials(base_materials_);
  reset_reference();
  if (sink) sink(record("isotropic", 0.0, 0.0));
  return out;
}

namespace {

// The loading rate: a user's axial_strain_rate is the nominal rate (constant wall speed,
// relative to the height at the start of the first loading stage); by default the true rate
// v_rel / H at which I = edot d sqrt(rho / p) equals the limit (GDR MiDi 2004), held constant by
// wall speeds proportional to the current height.
double default_rate(const LoadingSpec& spec, double mean_diameter, double density, double pressure) {
  if (spec.axial_strain_rate > 0.0) return spec.axial_strain_rate;
  return spec.max_inertial_number / (mean_diameter * std::sqrt(density / pressure));
}

}  // namespace

StageSummary Laboratory::oedometer(const LoadingSpec& spec, const RecordSink& sink) {
  if (cell_ != CellKind::periodic_lateral)
    throw InputError("stages/oedometer: needs the periodic-lateral cell (fixed lateral lengths, walls top and bottom)");
  Simulation& sim = *sim_;
  for (CellServo& s : sim.cell_servo()) s.active = false;
  sim.set_strain_rate(Vec3::Zero());
  return axial_loading("oedometer", spec, sink, {});
}

StageSummary Laboratory::triaxial(const LoadingSpec& spec, const RecordSink& sink) {
  if (cell_ != CellKind::walls) throw InputError("stages/triaxial: needs the cell of six walls");
  if (!(spec.confining > 0.0))
    throw InputError("stages/triaxial/confining: must be > 0 Pa (got " + to_text(spec.confining) + ")");
  Simulation& sim = *sim_;
  std::vector<int> lateral = {0, 1, 2, 3};
  for (int w : lateral) {
    Wall& wall = sim.walls()[w];
    wall.control = WallControl::stress;
    wall.target_stress = spec.confining;
    wall.relaxation = spec.relaxation;
  }
  return axial_loading("triaxial", spec, sink, lateral);
}

StageSummary Laboratory::axial_loading(const std::string& stage, const LoadingSpec& spec, const RecordSink& sink,
                                       const std::vector<int>& servo_walls) {
  if (!(spec.final_strain > 0.0 && spec.final_strain < 1.0))
    throw InputError("stages/" + stage + "/final_strain: must be in (0, 1) (got " + to_text(spec.final_strain) + ")");
  if (!(spec.record_every > 0.0)) throw InputError("stages/" + stage + "/record_every: must be > 0");
  // Strains are cumulative from the start of the first loading stage; a later stage continues.
  if (!loading_started_) {
    reset_reference();
    loading_started_ = true;
    strain_reached_ = 0.0;
  }
  const double start_strain = strain_reached_;
  if (!(spec.final_strain > start_strain))
    throw InputError("stages/" + stage + "/final_strain: must exceed the strain the previous loading stage reached (" +
                     to_text(start_strain) + "); final_strain is cumulative (unloading is not supported yet)");
  ++stage_index_;
  Simulation& sim = *sim_;
  sim.set_local_damping(spec.local_damping);
  const double p = std::max(sample_stress().trace() / 3.0, 1.0);
  const bool true_rate = !(spec.axial_strain_rate > 0.0);
  const double rate = default_rate(spec, mean_diameter_, density_, p);
  Wall& bottom = sim.walls()[bottom_];
  Wall& top = sim.walls()[top_];
  bottom.control = top.control = WallControl::velocity;
  // Each wall moves at half the relative speed: rate x H (true rate) or rate x H0 (nominal).
  auto set_speed = [&] {
    const double speed = 0.5 * rate * (true_rate ? top.position - bottom.position : height0_);
    bottom.velocity = +speed;
    top.velocity = -speed;
    for (int w : servo_walls) sim.walls()[w].max_speed = 10.0 * speed;
    return speed;
  };
  set_speed();

  StageSummary out;
  const std::uint64_t start = sim.steps_done();
  // Duration: nominal strain e = (H0 - H) / H0; at a constant true rate H = H_s exp(-rate t).
  const double duration = true_rate ? std::log((1.0 - start_strain) / (1.0 - spec.final_strain)) / rate
                                    : (spec.final_strain - start_strain) / rate;
  const double steps_needed = std::ceil(duration / sim.time_step());
  if (!(steps_needed < 1e12))
    throw InputError("stages/" + stage + "/axial_strain_rate: the stage would need " + to_text(steps_needed) +
                     " steps; raise the rate (or leave it 0 for the rate of max_inertial_number)");
  const auto total = static_cast<std::uint64_t>(steps_needed);
  // Grid points start + k record_every (k = 1, 2, ...), then the final strain.
  std::uint64_t k = 1;
  double next = start_strain + spec.record_every;
  auto strain = [&] { return (height0_ - (top.position - bottom.position)) / height0_; };
  for (std::uint64_t s = 0; s < total + 1; ++s) {
    const double speed = true_rate ? set_speed() : bottom.velocity;
    sim.step();
    const double e = strain();
    if (e + 1e-12 >= next || e >= spec.final_strain) {
      check_finite(stage);
      const double nominal = e >= spec.final_strain ? spec.final_strain : next;
      // The inertial number from the true strain rate: relative wall speed over current height.
      LabRecord r = record(stage, nominal, 2.0 * speed / (top.position - bottom.position));
      out.max_inertial_number = std::max(out.max_inertial_number, r.inertial_number);
      if (sink) sink(r);
      while (next <= e + 1e-12) next = start_strain + static_cast<double>(++k) * spec.record_every;
      if (e >= spec.final_strain) break;
    }
  }
  bottom.velocity = top.velocity = 0.0;
  strain_reached_ = spec.final_strain;
  out.steps = sim.steps_done() - start;
  out.quasi_static = out.max_inertial_number <= spec.max_inertial_number * (1.0 + 1e-9);
  return out;
}

}  // namespace sdem
