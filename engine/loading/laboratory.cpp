#include "engine/loading/laboratory.hpp"

#include "engine/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sdem {
Laboratory::Laboratory(Specimen specimen, CellKind cell, std::vector<Material> materials, Index wall_material,
                       ContactModel model, SimulationConfig config)
    : cell_(cell), base_materials_(materials), wall_material_(wall_material) {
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
    walls = box_walls(specimen.box_lo, specimen.box_hi, prototype);  // -x, +x, -y, +y, -z, +z
    for (int q = 0; q < 3; ++q) {
      wall_lo_[q] = 2 * q;
      wall_hi_[q] = 2 * q + 1;
    }
  } else {
    const bool z = cell == CellKind::periodic;
    domain.periodic = {true, true, z};
    domain.lo = specimen.box_lo;
    domain.length = specimen.box_hi - specimen.box_lo;
    if (!z) {
      Wall bottom = prototype, top = prototype;
      bottom.axis = top.axis = 2;
      bottom.normal_sign = +1;
      bottom.position = specimen.box_lo.z();
      top.normal_sign = -1;
      top.position = specimen.box_hi.z();
      walls = {bottom, top};
      wall_lo_[2] = 0;
      wall_hi_[2] = 1;
    }
  }
  sim_ = std::make_unique<Simulation>(std::move(specimen.particles), domain, std::move(materials), std::move(model),
                                      config, walls);
  sim_->compute_forces();
  reset_reference();
}

void Laboratory::set_overlap_limit(double fraction) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    throw InputError("overlap limit: must be in (0, 1], a fraction of the smaller radius (got " + to_text(fraction) +
                     ")");
  overlap_limit_ = fraction;
}

void Laboratory::set_safe_point(std::function<void()> hook, const std::atomic<bool>* interrupt) {
  hook_ = std::move(hook);
  interrupt_ = interrupt;
}

template <class Archive, class Self>
void Laboratory::fields(Archive& a, Self& self) {
  a.value(self.height0_);
  a.value(self.volume0_);
  a.value(self.stage_index_);
  a.value(self.loading_started_);
  a.value(self.strain_reached_);
  a.value(self.grid_origin_);
  a.value(self.overlap_limit_);
  a.value(self.peak_overlap_);
  a.value(self.cursor_);
}

void Laboratory::save(ArchiveWriter& a) const {
  sim_->save(a);
  fields(a, *this);
}

void Laboratory::load(ArchiveReader& a) {
  sim_->load(a);
  fields(a, *this);
  resume_ = true;
}

StageCursor Laboratory::stage_cursor(std::uint64_t start_steps, const StageSummary& summary) const {
  StageCursor c;
  c.stage = stage_index_;
  c.start_steps = start_steps;
  c.summary = summary;
  return c;
}

std::vector<Material> Laboratory::with_friction(double friction) const {
  std::vector<Material> m = base_materials_;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (i != wall_material_) m[i].friction = friction;
  return m;
}

bool Laboratory::resuming() {
  const bool r = resume_;
  resume_ = false;
  return r;
}

void Laboratory::safe_point() {
  if (hook_) hook_();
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

double Laboratory::axis_length(int q) const {
  if (!walled(q)) return sim_->domain().length[q];
  const std::vector<Wall>& w = sim_->walls();
  return w[wall_hi_[q]].position - w[wall_lo_[q]].position;
}

double Laboratory::axis_rate(int q) const {
  if (!walled(q)) return std::abs(sim_->domain().strain_rate[q]);
  const std::vector<Wall>& w = sim_->walls();
  return std::abs(w[wall_hi_[q]].velocity - w[wall_lo_[q]].velocity) / axis_length(q);
}

void Laboratory::drive_axis(int q, double rate, bool true_rate) {
  // The true rate: d ln L / dt = -rate (walls at speeds proportional to the current length); the
  // nominal rate: a constant speed, rate x the reference height.
  const double length = axis_length(q);
  if (!walled(q)) {
    sim_->cell_servo()[q].active = false;
    Vec3 r = sim_->domain().strain_rate;
    r[q] = true_rate ? -rate : -rate * height0_ / length;
    sim_->set_strain_rate(r);
    return;
  }
  const double speed = 0.5 * rate * (true_rate ? length : height0_);  // each wall: half the relative speed
  Wall& lo = sim_->walls()[wall_lo_[q]];
  Wall& hi = sim_->walls()[wall_hi_[q]];
  lo.control = hi.control = WallControl::velocity;
  lo.velocity = +speed;
  hi.velocity = -speed;
}

void Laboratory::servo_axis(int q, double target, double max_rate, double relaxation) {
  if (!walled(q)) {
    CellServo& s = sim_->cell_servo()[q];
    s.active = true;
    s.target_stress = target;
    s.max_strain_rate = max_rate;
    s.relaxation = relaxation;
    return;
  }
  for (int w : {wall_lo_[q], wall_hi_[q]}) {
    Wall& wall = sim_->walls()[w];
    wall.control = WallControl::stress;
    wall.target_stress = target;
    wall.max_speed = 0.5 * max_rate * axis_length(q);
    wall.relaxation = relaxation;
  }
}

void Laboratory::hold_axis(int q) {
  if (!walled(q)) {
    sim_->cell_servo()[q].active = false;
    Vec3 rate = sim_->domain().strain_rate;
    rate[q] = 0.0;
    sim_->set_strain_rate(rate);
    return;
  }
  for (int w : {wall_lo_[q], wall_hi_[q]}) {
    Wall& wall = sim_->walls()[w];
    wall.control = WallControl::velocity;
    wall.velocity = 0.0;
  }
}

double Laboratory::axis_stress(int q) const {
  if (!walled(q)) return contact_stress(sim_->state())(q, q);
  return 0.5 * (wall_stress(sim_->state(), wall_lo_[q]) + wall_stress(sim_->state(), wall_hi_[q]));
}

void Laboratory::check_finite(const std::string& stage) const {
  const Particles& p = sim_->particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.position[i].allFinite() || !p.velocity[i].allFinite())
      throw RunFailure(stage + ": non-finite state of particle " + std::to_string(p.id[i]) + " at step " +
                       std::to_string(sim_->steps_done()) + " (time step too large for the contacts?)");
  }
}

void Laboratory::step(const std::string& stage, StageSummary& summary) {
  if (coarse_ && interrupt_ && interrupt_->load(std::memory_order_relaxed))
    throw Interrupted(stage + ": interrupted between two resumable points");
  sim_->step();
  const double overlap = sim_->max_relative_overlap();  // found by the force loops of this step
  summary.peak_overlap = std::max(summary.peak_overlap, overlap);
  peak_overlap_ = std::max(peak_overlap_, overlap);
  if (!(overlap > overlap_limit_)) return;
  // Overlaps beyond the limit (a fraction of the smaller radius) leave the range the contact laws were made for.
  const Particles& p = sim_->particles();
  const ContactSet& c = sim_->pair_contacts();
  std::string between = "a sphere and a wall";
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double r = std::min(p.radius[c.first[k]], p.radius[c.second[k]]);
    if (c.overlap[k] / r == overlap)
      between = "particles " + std::to_string(p.id[c.first[k]]) + " and " + std::to_string(p.id[c.second[k]]);
  }
  throw RunFailure(stage + ": excessive overlap " + to_text(overlap) + " x the smaller radius between " + between +
                   " at step " + std::to_string(sim_->steps_done()) + ", above the overlap limit " +
                   to_text(overlap_limit_) + " (stress too high for the modulus? raise the limit or lower the load)");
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
  r.largest_overlap = max_relative_overlap(sim_->state());
  const double p = r.stress_contacts.trace() / 3.0;
  r.inertial_number = p > 0.0 ? std::abs(strain_rate) * mean_diameter_ * std::sqrt(density_ / p) : 0.0;
  r.step = sim_->steps_done();
  r.time = sim_->time();
  return r;
}

StageSummary Laboratory::isotropic(const IsotropicSpec& spec, const RecordSink& sink) {
  check_parameters(spec, "isotropic");
  if (loading_started_) throw InputError("isotropic: only the first stage may be isotropic");
  Simulation& sim = *sim_;
  const bool resumed = resuming();
  if (!resumed) {
    ++stage_index_;
    if (spec.friction >= 0.0) {
      sim.set_materials(with_friction(spec.friction));
    }
  }
  const StageSummary out = consolidate(spec, "isotropic", true, resumed);
  if (spec.friction >= 0.0) sim.set_materials(base_materials_);
  reset_reference();
  if (sink) sink(record("isotropic", 0.0, 0.0));
  return out;
}

StageSummary Laboratory::consolidate(const IsotropicSpec& spec, const std::string& stage, bool resumable,
                                     bool resumed) {
  Simulation& sim = *sim_;
  sim.set_local_damping(spec.local_damping);
  const double size = sample_box(sim.state()).length.maxCoeff();
  const double vmax = resumed                     ? cursor_.max_speed
                      : spec.max_wall_speed > 0.0 ? spec.max_wall_speed
                                                  : 1e-4 * size / sim.time_step();
  // The quasi-static cap: I = edot d sqrt(rho / p) <= max_inertial_number at the target pressure.
  const double inertial_scale = mean_diameter_ * std::sqrt(density_ / spec.pressure);  // I / edot [s]
  const double rate_cap = spec.max_inertial_number / inertial_scale;                   // [1/s]
  // Rate limit of each axis: the speed limit of a wall, or of a cell length, and the cap. A wall's
  // speed is set from the length before the step it moves in: (1 - cap dt) keeps |dL/dt| / L below
  // the cap for the length after it too.
  const double wall_cap = resumed ? cursor_.wall_cap : rate_cap * (1.0 - std::min(rate_cap * sim.time_step(), 0.5));
  auto limit = [&](int q) {
    return walled(q) ? std::min(wall_cap, 2.0 * vmax / axis_length(q)) : std::min(rate_cap, vmax / axis_length(q));
  };
  if (!resumed)
    for (int q = 0; q < 3; ++q) servo_axis(q, spec.pressure, limit(q), spec.relaxation);
  StageSummary out = resumed ? cursor_.summary : StageSummary{};
  const std::uint64_t start = resumed ? cursor_.start_steps : sim.steps_done();
  double worst = 1.0, ub = 1.0;
  bool done = false;
  while (sim.steps_done() - start < spec.max_steps) {
    for (std::uint64_t i = 0; i < spec.check_every; ++i) {
      step(stage, out);
      double edot = 0.0;
      for (int q = 0; q < 3; ++q) {
        edot = std::max(edot, axis_rate(q));
        servo_axis(q, spec.pressure, limit(q), spec.relaxation);  // the limit follows the shrinking lengths
      }
      out.peak_inertial_number = std::max(out.peak_inertial_number, edot * inertial_scale);
    }
    check_finite(stage);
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
    if (resumable) {
      cursor_ = stage_cursor(start, out);
      cursor_.max_speed = vmax;
      cursor_.wall_cap = wall_cap;
      safe_point();
    }
  }
  out.steps = sim.steps_done() - start;
  out.quasi_static = out.peak_inertial_number <= spec.max_inertial_number * (1.0 + kInertialTolerance);
  if (!done) {
    throw RunFailure(stage + ": not in equilibrium after " + std::to_string(out.steps) + " steps at " +
                     to_text(spec.pressure) + " Pa (largest error of a principal stress " + to_text(100.0 * worst) +
                     " %, unbalanced force ratio " + to_text(ub) +
                     "); raise max_steps, max_inertial_number or the wall speed limit");
  }
  // Hold the cell: walls and cell lengths fixed.
  for (int q = 0; q < 3; ++q) hold_axis(q);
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

// Steps of a loading leg between two points it can be resumed from.
constexpr std::uint64_t kLegSafePointEvery = 100;

// The friction coefficient of a stuck contact: mu F_n far above any tangential force [-].
constexpr double kStickingFriction = 1e9;

// A stress-ended leg may travel at most this axial strain before it fails [-].
constexpr double kMaxStressLegStrain = 0.5;
// The slowest an unloading leg at the default rate gets, against its start rate [-]: I stays at
// the limit down to a mean stress of 1 % of the leg's start.
constexpr double kMinUnloadingRate = 0.1;

}  // namespace

StageSummary Laboratory::oedometer(const LoadingSpec& spec, const RecordSink& sink) {
  return axial_loading("oedometer", spec, sink, false);
}

StageSummary Laboratory::triaxial(const LoadingSpec& spec, const RecordSink& sink) {
  return axial_loading("triaxial", spec, sink, true);
}

StageSummary Laboratory::axial_loading(const std::string& stage, const LoadingSpec& spec, const RecordSink& sink,
                                       bool triaxial) {
  check_parameters(spec, stage);
  const bool by_stress = spec.final_axial_stress.has_value();
  const bool resumed = resuming();
  // Strains are cumulative from the start of the first loading stage; a later stage continues.
  if (!resumed && !loading_started_) {
    reset_reference();
    loading_started_ = true;
    strain_reached_ = 0.0;
    grid_origin_ = 0.0;
  }
  const double start_strain = strain_reached_;
  if (!resumed && !by_stress && spec.final_strain == start_strain)
    throw InputError(stage + "/final_strain: equals the strain the stage starts from (" + to_text(start_strain) +
                     "); final_strain is cumulative since the first loading stage");
  if (!resumed) ++stage_index_;
  Simulation& sim = *sim_;
  sim.set_local_damping(spec.local_damping);
  const double p = resumed ? 0.0 : std::max(sample_stress().trace() / 3.0, 1.0);
  const bool true_rate = !(spec.axial_strain_rate > 0.0);
  const double rate0 = resumed ? cursor_.rate0 : default_rate(spec, mean_diameter_, density_, p);
  double rate = resumed ? cursor_.rate : rate0, p_last = resumed ? cursor_.p_last : p;
  // dir = +1 loads (compresses), -1 unloads.
  const double dir = resumed     ? cursor_.dir
                     : by_stress ? (*spec.final_axial_stress >= axis_stress(2) ? 1.0 : -1.0)
                                 : (spec.final_strain > start_strain ? 1.0 : -1.0);
  auto strain = [&] { return (height0_ - axis_length(2)) / height0_; };
  if (!resumed)
    for (int q = 0; q < 2; ++q) hold_axis(q);
  // Each step: the axial drive, and the lateral servo's limit (the lateral lengths may change 10x
  // as fast as the height). A strain-ended leg lands on its final strain: the step that would pass
  // it moves the axis exactly there (the length changes by -edot L dt in a step, walls or cell).
  const double final_length = height0_ * (1.0 - spec.final_strain);
  bool landing = false;
  double edot = resumed ? cursor_.edot : 0.0;  // the leg's true strain rate, compression + [1/s]
  auto drive = [&] {
    const double length = axis_length(2);
    edot = dir * (true_rate ? rate : rate * height0_ / length);
    if (!by_stress && dir * (final_length - length * (1.0 - edot * sim.time_step())) >= 0.0) {
      landing = true;
      drive_axis(2, (1.0 - final_length / length) / sim.time_step(), true);
    } else {
      drive_axis(2, dir * rate, true_rate);
    }
    if (triaxial) {
      const double lateral = 10.0 * rate * (true_rate ? axis_length(2) : height0_);  // |dL/dt| limit [m/s]
      for (int q = 0; q < 2; ++q) servo_axis(q, spec.confining, lateral / axis_length(q), spec.relaxation);
    }
  };
  StageSummary out = resumed ? cursor_.summary : StageSummary{};
  const std::uint64_t start = resumed ? cursor_.start_steps : sim.steps_done();
  double duration = std::numeric_limits<double>::infinity();  // [s]
  if (!by_stress) {
    // Duration: nominal strain e = (H0 - H) / H0; at a constant true rate H = H_s exp(-rate t).
    // (An unloading leg at the default rate may slow down to kMinUnloadingRate x its start rate.)
    const double slowest = true_rate && dir < 0 ? kMinUnloadingRate * rate0 : rate0;
    duration = true_rate ? std::abs(std::log((1.0 - start_strain) / (1.0 - spec.final_strain))) / slowest
                         : std::abs(spec.final_strain - start_strain) / slowest;
    const double steps_needed = std::ceil(duration / sim.time_step());
    if (!(steps_needed < 1e12))
      throw InputError(stage + "/axial_strain_rate: the stage would need " + to_text(steps_needed) +
                       " steps; raise the rate (or leave it 0 for the rate of max_inertial_number)");
  }
  const double start_time = resumed ? cursor_.start_time : sim.time();
  // Grid points grid_origin_ + k record_every beyond the start in the direction of travel, then the end.
  double k = std::floor((start_strain - grid_origin_) / spec.record_every);
  auto grid = [&](double j) { return grid_origin_ + j * spec.record_every; };
  if (dir > 0) {
    while (grid(k) <= start_strain + 1e-12) ++k;
  } else {
    ++k;
    while (grid(k) >= start_strain - 1e-12) --k;
  }
  if (resumed) k = cursor_.grid_index;
  double next = grid(k);
  // Stress-ended legs: walls give sigma_zz every step; on a periodic axis Love-Weber every 10 steps.
  const std::uint64_t stress_every = walled(2) ? 1 : 10;
  double e = strain();
  for (std::uint64_t s = resumed ? cursor_.step : 0;; ++s) {
    // Unloading at the default rate: as the stress drops, the rate follows I = max_inertial_number
    // from the current mean stress (every 100 steps), down to kMinUnloadingRate x the start rate.
    // The stress of the next check is extrapolated from the last two (p_now^2 / p_last), so that
    // I stays below the limit until then.
    if (true_rate && dir < 0 && s % 100 == 0 && s > 0) {
      const double p_now = std::max(sample_stress().trace() / 3.0, 1.0);
      const double p_next = std::min(p_now, p_now * p_now / p_last);
      p_last = p_now;
      rate = std::max(kMinUnloadingRate * rate0, std::min(rate, default_rate(spec, mean_diameter_, density_, p_next)));
    }
    drive();
    step(stage, out);
    e = strain();
    bool end = false;
    if (by_stress) {
      if (s % stress_every == stress_every - 1 && dir * (axis_stress(2) - *spec.final_axial_stress) >= 0.0) end = true;
      if (std::abs(e - start_strain) > kMaxStressLegStrain || e >= 0.99)
        throw RunFailure(stage + ": final_axial_stress " + to_text(*spec.final_axial_stress) +
                         " Pa not reached after an axial strain of " + to_text(std::abs(e - start_strain)) +
                         " (axial stress " + to_text(axis_stress(2)) + " Pa)");
    } else {
      end = landing || dir * (e - spec.final_strain) >= 0.0 || sim.time() - start_time >= duration;
    }
    if (dir * (e - next) >= -1e-12 || end) {
      check_finite(stage);
      const double nominal = end ? (by_stress ? e : spec.final_strain) : next;
      // The inertial number from the leg's true strain rate v_rel / H (not the landing step's).
      LabRecord r = record(stage, nominal, edot);
      out.peak_inertial_number = std::max(out.peak_inertial_number, r.inertial_number);
      if (sink) sink(r);
      while (dir * (e - next) >= -1e-12) {
        k += dir;
        next = grid(k);
      }
      if (end) break;
    }
    if (s % kLegSafePointEvery == kLegSafePointEvery - 1) {
      cursor_ = stage_cursor(start, out);
      cursor_.rate = rate;
      cursor_.rate0 = rate0;
      cursor_.p_last = p_last;
      cursor_.dir = dir;
      cursor_.edot = edot;
      cursor_.duration = duration;
      cursor_.start_time = start_time;
      cursor_.grid_index = k;
      cursor_.step = s + 1;
      safe_point();
    }
  }
  for (int q = 0; q < 3; ++q) hold_axis(q);
  strain_reached_ = by_stress ? e : spec.final_strain;
  grid_origin_ = by_stress ? 0.0 : spec.final_strain;
  out.steps = sim.steps_done() - start;
  out.quasi_static = out.peak_inertial_number <= spec.max_inertial_number * (1.0 + kInertialTolerance);
  return out;
}

void Laboratory::relax(const std::string& stage, double unbalanced, std::uint64_t max_steps, StageSummary& out) {
  // At least one round of steps at rest: the forces of the last strained step still hold the
  // viscous part of the cell's affine motion, and a symmetric packing can balance at any speed.
  constexpr std::uint64_t kEvery = 50;
  const std::uint64_t start = sim_->steps_done();
  for (std::uint64_t i = 0; i < kEvery; ++i) step(stage, out);
  double ub = unbalanced_force_ratio(sim_->state());
  while (!(ub < unbalanced)) {
    if (sim_->steps_done() - start >= max_steps)
      throw RunFailure(stage + ": no equilibrium after " + std::to_string(max_steps) +
                       " steps (unbalanced force ratio " + to_text(ub) + ", asked below " + to_text(unbalanced) +
                       "); raise max_steps or unbalanced");
    for (std::uint64_t i = 0; i < kEvery; ++i) step(stage, out);
    check_finite(stage);
    ub = unbalanced_force_ratio(sim_->state());
  }
}

void Laboratory::strain_cell(const Vec3& target, std::uint64_t n, const std::string& stage, StageSummary& out) {
  // d ln L / dt chosen each step so that the lengths land on the target after n steps
  // (L <- L (1 + rate dt) in the integrator).
  const double dt = sim_->time_step();
  for (std::uint64_t i = 0; i < n; ++i) {
    const Vec3& length = sim_->domain().length;
    Vec3 rate;
    for (int q = 0; q < 3; ++q)
      rate[q] = (std::pow(target[q] / length[q], 1.0 / static_cast<double>(n - i)) - 1.0) / dt;
    sim_->set_strain_rate(rate);
    step(stage, out);
  }
  sim_->set_strain_rate(Vec3::Zero());
}

StageSummary Laboratory::stiffness(const StiffnessSpec& spec, const RecordSink& sink) {
  const std::string stage = "stiffness";
  if (cell_ != CellKind::periodic)
    throw InputError("stiffness: needs a fully periodic cell (the probes strain the periodic cell)");
  if (spec.pressures.size() < 2) throw InputError("stiffness/pressures: give at least 2 pressures");
  for (std::size_t i = 0; i < spec.pressures.size(); ++i)
    if (!(spec.pressures[i] > 0.0) || (i > 0 && !(spec.pressures[i] > spec.pressures[i - 1])))
      throw InputError("stiffness/pressures: must be > 0 Pa and strictly ascending (got " + to_text(spec.pressures[i]) +
                       " at " + std::to_string(i) + ")");
  check_parameters(spec, "stiffness");
  const bool resumed = resuming();
  if (!resumed) ++stage_index_;
  StageSummary out = resumed ? cursor_.summary : StageSummary{};
  const std::uint64_t start = resumed ? cursor_.start_steps : sim_->steps_done();
  const double a = spec.amplitude;
  for (std::size_t point = resumed ? cursor_.point : 0; point < spec.pressures.size(); ++point) {
    const double pressure = spec.pressures[point];
    coarse_ = true;  // resumable only between pressures
    IsotropicSpec iso = spec.consolidation;
    iso.pressure = pressure;
    const StageSummary c = consolidate(iso, stage, false, false);
    out.peak_inertial_number = std::max(out.peak_inertial_number, c.peak_inertial_number);
    out.peak_overlap = std::max(out.peak_overlap, c.peak_overlap);
    sim_->set_local_damping(spec.local_damping);
    if (!spec.sliding) {
      // Contacts at the Coulomb limit after the consolidation would slide under a probe of any
      // amplitude (a response neither linear nor symmetric): the probes keep them stuck.
      sim_->set_materials(with_friction(kStickingFriction));
    }
    relax(stage, spec.unbalanced, spec.max_steps, out);
    LabRecord r = record(stage, pressure, 0.0);
    const Vec3 base = sim_->domain().length;
    // Two-sided increments of strain e (compression +): the stress at +e and at -e, each from
    // equilibrium and back to it, and the strains the cell reached. Each side's response is taken
    // against the mean of the equilibrium stresses before and after it, so that a slow drift of
    // the packing (creep, which the unbalanced-force criterion does not stop) cancels to first order.
    auto probe = [&](const Vec3& e, Mat3 sigma[2], Vec3 strain[2]) {
      Mat3 before = sample_stress();
      for (int side = 0; side < 2; ++side) {
        const double sign = side == 0 ? 1.0 : -1.0;
        strain_cell(base.cwiseProduct(Vec3::Ones() - sign * e), spec.apply_steps, stage, out);
        relax(stage, spec.unbalanced, spec.max_steps, out);
        const Mat3 strained = sample_stress();
        strain[side] = -(sim_->domain().length - base).cwiseQuotient(base);
        strain_cell(base, spec.apply_steps, stage, out);
        relax(stage, spec.unbalanced, spec.max_steps, out);
        const Mat3 after = sample_stress();
        sigma[side] = strained - 0.5 * (before + after);
        before = after;
      }
    };
    Mat3 s[2];
    Vec3 e[2];
    probe(Vec3(a, a, a), s, e);  // volumetric
    r.bulk_modulus = (s[0].trace() - s[1].trace()) / 3.0 / (e[0].sum() - e[1].sum());
    probe(Vec3(a, -a, 0.0), s, e);  // pure shear in x-y
    r.shear_modulus =
        ((s[0](0, 0) - s[0](1, 1)) - (s[1](0, 0) - s[1](1, 1))) / (2.0 * ((e[0][0] - e[0][1]) - (e[1][0] - e[1][1])));
    probe(Vec3(0.0, 0.0, a), s, e);  // axial, lateral strains zero
    r.constrained_modulus = (s[0](2, 2) - s[1](2, 2)) / (e[0][2] - e[1][2]);
    if (!spec.sliding) sim_->set_materials(base_materials_);
    if (sink) sink(r);
    coarse_ = false;
    if (point + 1 < spec.pressures.size()) {
      cursor_ = stage_cursor(start, out);
      cursor_.point = point + 1;
      safe_point();
    }
  }
  out.steps = sim_->steps_done() - start;
  return out;
}

}  // namespace sdem
