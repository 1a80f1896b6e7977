// The laboratory's small-strain stiffness stage: at each pressure re-consolidate, relax, then
// two-sided strain probes of the periodic cell (docs/PHYSICS.md, "Small-strain stiffness").
#include "engine/loading/laboratory.hpp"

#include "engine/core/error.hpp"

#include <algorithm>
#include <cmath>

namespace sdem {
namespace {

// The friction coefficient of a stuck contact: mu F_n far above any tangential force [-].
constexpr double kStickingFriction = 1e9;

}  // namespace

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
  sim_->set_time_step_safety(base_time_step_safety_, !resumed);
  StageSummary out = resumed ? cursor_.summary : StageSummary{};
  const std::uint64_t start = resumed ? cursor_.start_steps : sim_->steps_done();
  const double a = spec.amplitude;
  for (std::size_t point = resumed ? std::get<StiffnessCursor>(cursor_.state).point : 0; point < spec.pressures.size();
       ++point) {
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
    if (point + 1 < spec.pressures.size()) save_point(start, out, StiffnessCursor{point + 1});
  }
  out.steps = sim_->steps_done() - start;
  return out;
}

}  // namespace sdem
