#include "engine/loading/laboratory.hpp"

#include "engine/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sdem {
namespace {

// The alternative `index` of a variant, default-constructed (a stage cursor read back).
template <std::size_t I = 0, class Variant>
void emplace_alternative(Variant& v, std::size_t index) {
  if constexpr (I < std::variant_size_v<Variant>) {
    if (index == I) {
      v.template emplace<I>();
      return;
    }
    emplace_alternative<I + 1>(v, index);
  } else {
    throw std::runtime_error("archive: no stage cursor of kind " + std::to_string(index));
  }
}

}  // namespace

Laboratory::Laboratory(Specimen specimen, CellKind cell, std::vector<Material> materials, Index wall_material,
                       ContactModel model, SimulationConfig config)
    : cell_(cell),
      base_materials_(materials),
      base_time_step_safety_(config.time_step_safety),
      wall_material_(wall_material) {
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
  std::array<int, 3> wall_lo{-1, -1, -1}, wall_hi{-1, -1, -1};  // wall indices of each axis; -1 on a periodic one
  Wall prototype;
  prototype.material = wall_material;
  if (cell == CellKind::walls) {
    walls = box_walls(specimen.box_lo, specimen.box_hi, prototype);  // -x, +x, -y, +y, -z, +z
    for (int q = 0; q < 3; ++q) {
      wall_lo[q] = 2 * q;
      wall_hi[q] = 2 * q + 1;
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
      wall_lo[2] = 0;
      wall_hi[2] = 1;
    }
  }
  sim_ = std::make_unique<Simulation>(std::move(specimen.particles), domain, std::move(materials), std::move(model),
                                      config, walls);
  axes_ = CellAxes(*sim_, wall_lo, wall_hi);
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
  a.value(self.cursor_.stage);
  a.value(self.cursor_.start_steps);
  a.value(self.cursor_.summary);
}

void Laboratory::save(ArchiveWriter& a) const {
  sim_->save(a);
  fields(a, *this);
  a.value(static_cast<std::uint32_t>(cursor_.state.index()));
  std::visit([&](const auto& state) { a.value(state); }, cursor_.state);
}

void Laboratory::load(ArchiveReader& a) {
  sim_->load(a);
  fields(a, *this);
  emplace_alternative(cursor_.state, a.get<std::uint32_t>());
  std::visit([&](auto& state) { a.value(state); }, cursor_.state);
  resume_ = true;
}

void Laboratory::save_point(std::uint64_t start_steps, const StageSummary& summary, const StageState& state) {
  cursor_.stage = stage_index_;
  cursor_.start_steps = start_steps;
  cursor_.summary = summary;
  cursor_.state = state;
  safe_point();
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
  r.elastic_energy = elastic_energy(sim_->state());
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
  sim.set_time_step_safety(base_time_step_safety_, !resumed);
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
  const IsotropicCursor* saved = resumed ? &std::get<IsotropicCursor>(cursor_.state) : nullptr;
  const double vmax = resumed                     ? saved->max_speed
                      : spec.max_wall_speed > 0.0 ? spec.max_wall_speed
                                                  : 1e-4 * size / sim.time_step();
  // The quasi-static cap: I = edot d sqrt(rho / p) <= max_inertial_number at the target pressure.
  const double inertial_scale = mean_diameter_ * std::sqrt(density_ / spec.pressure);  // I / edot [s]
  const double rate_cap = spec.max_inertial_number / inertial_scale;                   // [1/s]
  // Rate limit of each axis: the speed limit of a wall, or of a cell length, and the cap. A wall's
  // speed is set from the length before the step it moves in: (1 - cap dt) keeps |dL/dt| / L below
  // the cap for the length after it too.
  const double wall_cap = resumed ? saved->wall_cap : rate_cap * (1.0 - std::min(rate_cap * sim.time_step(), 0.5));
  auto limit = [&](int q) {
    return axes_.walled(q) ? std::min(wall_cap, 2.0 * vmax / axes_.length(q))
                           : std::min(rate_cap, vmax / axes_.length(q));
  };
  if (!resumed)
    for (int q = 0; q < 3; ++q) axes_.servo(q, spec.pressure, limit(q), spec.relaxation);
  StageSummary out = resumed ? cursor_.summary : StageSummary{};
  const std::uint64_t start = resumed ? cursor_.start_steps : sim.steps_done();
  double worst = 1.0, ub = 1.0;
  bool done = false;
  while (sim.steps_done() - start < spec.max_steps) {
    for (std::uint64_t i = 0; i < spec.check_every; ++i) {
      step(stage, out);
      double edot = 0.0;
      for (int q = 0; q < 3; ++q) {
        edot = std::max(edot, axes_.rate(q));
        axes_.servo(q, spec.pressure, limit(q), spec.relaxation);  // the limit follows the shrinking lengths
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
    if (resumable) save_point(start, out, IsotropicCursor{vmax, wall_cap});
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
  for (int q = 0; q < 3; ++q) axes_.hold(q);
  return out;
}

namespace {

// The loading rate: a user's axial_strain_rate is the nominal rate (constant wall speed,
// relative to the height at the start of the first loading stage); by default the true rate
// v_rel / H at which I = edot d sqrt(rho / p) equals the limit (GDR MiDi 2004) at the mean
// stress p, followed as p changes (follow_stress), by wall speeds proportional to the height.
double default_rate(const LoadingSpec& spec, double mean_diameter, double density, double pressure) {
  if (spec.axial_strain_rate > 0.0) return spec.axial_strain_rate;
  return spec.max_inertial_number / (mean_diameter * std::sqrt(density / pressure));
}

// Steps of a loading leg between two points it can be resumed from.
constexpr std::uint64_t kLegSafePointEvery = 100;
// Steps between two updates of the default rate's target (from the Love-Weber mean stress).
constexpr std::uint64_t kRateUpdateEvery = 100;
// The default rate moves towards its target by at most these relative changes per step [-]:
// slowly up (0.1 %: 10 % over an update interval), ten times as fast down (the stress can
// drop quickly on unloading and after a peak).
constexpr double kRateRise = 1e-3;
constexpr double kRateFall = 1e-2;

// A stress-ended leg may travel at most this axial strain before it fails [-].
constexpr double kMaxStressLegStrain = 0.5;
// The slowest the default rate gets, against the leg's start rate [-]: I stays at the limit down
// to a mean stress of 1 % of the leg's start.
constexpr double kSlowestRate = 0.1;

}  // namespace

StageSummary Laboratory::oedometer(const LoadingSpec& spec, const RecordSink& sink) {
  return axial_loading("oedometer", spec, sink, false);
}

StageSummary Laboratory::triaxial(const LoadingSpec& spec, const RecordSink& sink) {
  return axial_loading("triaxial", spec, sink, true);
}

LoadingCursor Laboratory::begin_leg(const std::string& stage, const LoadingSpec& spec, double start_strain) const {
  const bool by_stress = spec.final_axial_stress.has_value();
  const bool true_rate = !(spec.axial_strain_rate > 0.0);
  const double p = std::max(sample_stress().trace() / 3.0, 1.0);
  LoadingCursor leg;
  leg.rate0 = default_rate(spec, mean_diameter_, density_, p);
  leg.rate = leg.rate0;
  leg.target = leg.rate0;
  leg.p_last = p;
  leg.dir = by_stress ? (*spec.final_axial_stress >= axes_.stress(2) ? 1.0 : -1.0)
                      : (spec.final_strain > start_strain ? 1.0 : -1.0);
  leg.duration = std::numeric_limits<double>::infinity();
  if (!by_stress) {
    // Duration: nominal strain e = (H0 - H) / H0; at a constant true rate H = H_s exp(-rate t).
    // (A leg at the default rate may slow down to kSlowestRate x its start rate.)
    const double slowest = true_rate ? kSlowestRate * leg.rate0 : leg.rate0;
    leg.duration = true_rate ? std::abs(std::log((1.0 - start_strain) / (1.0 - spec.final_strain))) / slowest
                             : std::abs(spec.final_strain - start_strain) / slowest;
    const double steps_needed = std::ceil(leg.duration / sim_->time_step());
    if (!(steps_needed < 1e12))
      throw InputError(stage + "/axial_strain_rate: the stage would need " + to_text(steps_needed) +
                       " steps; raise the rate (or leave it 0 for the rate of max_inertial_number)");
  }
  leg.start_time = sim_->time();
  // Grid points grid_origin_ + k record_every beyond the start in the direction of travel, then the end.
  double k = std::floor((start_strain - grid_origin_) / spec.record_every);
  auto grid = [&](double j) { return grid_origin_ + j * spec.record_every; };
  if (leg.dir > 0) {
    while (grid(k) <= start_strain + 1e-12) ++k;
  } else {
    ++k;
    while (grid(k) >= start_strain - 1e-12) --k;
  }
  leg.grid_index = k;
  return leg;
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
  sim.set_time_step_safety(spec.time_step_safety.value_or(base_time_step_safety_), !resumed);
  sim.set_local_damping(spec.local_damping);
  const bool true_rate = !(spec.axial_strain_rate > 0.0);
  LoadingCursor leg = resumed ? std::get<LoadingCursor>(cursor_.state) : begin_leg(stage, spec, start_strain);
  const double dir = leg.dir;
  auto strain = [&] { return (height0_ - axes_.length(2)) / height0_; };
  if (!resumed)
    for (int q = 0; q < 2; ++q) axes_.hold(q);
  // Each step: the axial drive, and the lateral servo's limit (the lateral lengths may change 10x
  // as fast as the height). A strain-ended leg lands on its final strain: the step that would pass
  // it moves the axis exactly there (the length changes by -edot L dt in a step, walls or cell).
  const double final_length = height0_ * (1.0 - spec.final_strain);
  bool landing = false;
  auto drive = [&] {
    const double length = axes_.length(2);
    leg.edot = dir * (true_rate ? leg.rate : leg.rate * height0_ / length);
    if (!by_stress && dir * (final_length - length * (1.0 - leg.edot * sim.time_step())) >= 0.0) {
      landing = true;
      axes_.drive(2, (1.0 - final_length / length) / sim.time_step(), true, height0_);
    } else {
      axes_.drive(2, dir * leg.rate, true_rate, height0_);
    }
    if (triaxial) {
      const double lateral = 10.0 * leg.rate * (true_rate ? axes_.length(2) : height0_);  // |dL/dt| limit [m/s]
      for (int q = 0; q < 2; ++q) axes_.servo(q, spec.confining, lateral / axes_.length(q), spec.relaxation);
    }
  };
  StageSummary out = resumed ? cursor_.summary : StageSummary{};
  const std::uint64_t start = resumed ? cursor_.start_steps : sim.steps_done();
  double k = leg.grid_index;
  auto grid = [&](double j) { return grid_origin_ + j * spec.record_every; };
  double next = grid(k);
  // Stress-ended legs: walls give sigma_zz every step; on a periodic axis Love-Weber every 10 steps.
  const std::uint64_t stress_every = axes_.walled(2) ? 1 : 10;
  double e = strain();
  for (std::uint64_t s = leg.step;; ++s) {
    if (true_rate) {
      if (s % kRateUpdateEvery == 0 && s > 0) follow_stress(spec, leg);
      leg.rate = std::clamp(leg.target, leg.rate * (1.0 - kRateFall), leg.rate * (1.0 + kRateRise));
    }
    drive();
    step(stage, out);
    e = strain();
    bool end = false;
    if (by_stress) {
      if (s % stress_every == stress_every - 1 && dir * (axes_.stress(2) - *spec.final_axial_stress) >= 0.0) end = true;
      if (std::abs(e - start_strain) > kMaxStressLegStrain || e >= 0.99)
        throw RunFailure(stage + ": final_axial_stress " + to_text(*spec.final_axial_stress) +
                         " Pa not reached after an axial strain of " + to_text(std::abs(e - start_strain)) +
                         " (axial stress " + to_text(axes_.stress(2)) + " Pa)");
    } else {
      end = landing || dir * (e - spec.final_strain) >= 0.0 || sim.time() - leg.start_time >= leg.duration;
    }
    if (dir * (e - next) >= -1e-12 || end) {
      check_finite(stage);
      const double nominal = end ? (by_stress ? e : spec.final_strain) : next;
      // The inertial number from the leg's true strain rate v_rel / H (not the landing step's).
      LabRecord r = record(stage, nominal, leg.edot);
      out.peak_inertial_number = std::max(out.peak_inertial_number, r.inertial_number);
      if (sink) sink(r);
      while (dir * (e - next) >= -1e-12) {
        k += dir;
        next = grid(k);
      }
      if (end) break;
    }
    if (s % kLegSafePointEvery == kLegSafePointEvery - 1) {
      leg.grid_index = k;
      leg.step = s + 1;
      save_point(start, out, leg);
    }
  }
  for (int q = 0; q < 3; ++q) axes_.hold(q);
  strain_reached_ = by_stress ? e : spec.final_strain;
  grid_origin_ = by_stress ? 0.0 : spec.final_strain;
  out.steps = sim.steps_done() - start;
  out.quasi_static = out.peak_inertial_number <=
                     spec.max_inertial_number * (1.0 + (true_rate ? kLoadingInertialBand : kInertialTolerance));
  return out;
}

void Laboratory::follow_stress(const LoadingSpec& spec, LoadingCursor& leg) const {
  // The default rate follows I = max_inertial_number at the mean stress expected until the next
  // update: the stress now, or where it is falling, extrapolated from the last two (p_now^2 /
  // p_last), so that I stays below the limit until then; never below kSlowestRate x the start.
  const double p_now = std::max(sample_stress().trace() / 3.0, 1.0);
  const double p_next = std::min(p_now, p_now * p_now / leg.p_last);
  leg.p_last = p_now;
  leg.target = std::max(kSlowestRate * leg.rate0, default_rate(spec, mean_diameter_, density_, p_next));
}

}  // namespace sdem
