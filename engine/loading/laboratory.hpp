#pragma once
/// The virtual laboratory: a specimen in a cell (six walls; periodic lateral boundaries with rigid
/// top and bottom walls; or a fully periodic cell), brought to an isotropic stress and then loaded
/// by 1D consolidation (oedometer) or drained triaxial compression, in legs that load or unload to
/// an axial strain or an axial stress, with records at fixed increments of axial strain.
/// Engine-level: no I/O; records go to a callback. docs/PHYSICS.md, "Laboratory".
///
/// Each axis of the cell is driven either by its pair of walls or by the periodic cell length;
/// the stages say what each axis does (hold, strain-controlled, stress-controlled) and the
/// laboratory maps that onto walls or cell alike.
#include "engine/contact/laws.hpp"
#include "engine/core/material.hpp"
#include "engine/core/parameter.hpp"
#include "engine/loading/cell_axes.hpp"
#include "engine/measure/measure.hpp"
#include "engine/setup/specimen.hpp"
#include "engine/simulation.hpp"

#include <array>
#include <atomic>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <variant>

namespace sdem {

/// The most steps a stage may be given (`max_steps`).
inline constexpr std::int64_t kMaxStageSteps = 1'000'000'000'000LL;
/// A stage is quasi-static while its peak inertial number stays within this relative margin of
/// its max_inertial_number (the rate is set to the limit itself; rounding may cross it) [-].
inline constexpr double kInertialTolerance = 1e-9;
/// A loading leg at the default rate is quasi-static while its peak inertial number (at the
/// records) stays within this relative margin of max_inertial_number: the rate follows the stress
/// every 100 steps, so I can pass the target by a little between two updates (where the stress
/// falls) [-]. docs/PHYSICS.md, "Loading rate".
inline constexpr double kLoadingInertialBand = 0.02;

enum class CellKind {
  walls,             ///< (a) a box of six rigid walls
  periodic_lateral,  ///< (b) periodic x and y (a deformable periodic cell), walls at bottom and top (z)
  periodic,          ///< (c) periodic x, y and z: no walls (YADE's PeriTriaxController, LAMMPS fix deform)
};

/// One record of a stage (the same strain grid in every realisation).
struct LabRecord {
  std::string stage;                 ///< "isotropic", "oedometer", "triaxial"
  int stage_index = 0;               ///< index of the stage in the laboratory's sequence (0 = the first)
  double nominal_strain = 0.0;       ///< grid point of axial strain since the start of the first loading stage,
                                     ///< cumulative over the test [-] (end of isotropic: 0)
  double axial_strain = 0.0;         ///< -(H - H0) / H0, H0 at the start of the first loading stage, compression + [-]
  double volumetric_strain = 0.0;    ///< -(V - V0) / V0, V0 likewise, compression + [-]
  Mat3 stress_walls = Mat3::Zero();  ///< wall stresses per axis (diagonal) [Pa]
  Mat3 stress_contacts = Mat3::Zero();  ///< Love-Weber [Pa]
  double porosity = 0.0;
  Coordination coordination{};
  CaseStatistics cases;
  double unbalanced = 0.0;
  double kinetic_energy = 0.0;   ///< [J]
  double elastic_energy = 0.0;   ///< stored in the contacts (measure.hpp, elastic_energy) [J]
  double inertial_number = 0.0;  ///< edot d_mean sqrt(rho / p), edot the true strain rate v_rel / H [-]
  double largest_overlap = 0.0;  ///< largest overlap / smaller radius at this instant [-]
  /// Stiffness stage only (NaN elsewhere), from two-sided strain probes at this record's state [Pa].
  double bulk_modulus = std::numeric_limits<double>::quiet_NaN();         ///< K = dp / d eps_v
  double shear_modulus = std::numeric_limits<double>::quiet_NaN();        ///< G from pure shear (+a, -a, 0)
  double constrained_modulus = std::numeric_limits<double>::quiet_NaN();  ///< M = d sigma_zz / d eps_zz, lateral 0
  std::uint64_t step = 0;
  double time = 0.0;  ///< [s]

  /// Every field once (those of `cases` one by one), in the order of the checkpoint archive:
  /// f(field) for each. A new field is one line here; the archive follows.
  template <class Self, class F>
  static void for_each_field(Self& r, F&& f) {
    f(r.stage);
    f(r.stage_index);
    f(r.nominal_strain);
    f(r.axial_strain);
    f(r.volumetric_strain);
    f(r.stress_walls);
    f(r.stress_contacts);
    f(r.porosity);
    f(r.coordination);
    f(r.cases.count);
    f(r.cases.share);
    f(r.cases.mean_normal_force);
    f(r.cases.bin_min);
    f(r.cases.bin_width);
    f(r.cases.bin_count);
    f(r.cases.bin_mean_force);
    f(r.unbalanced);
    f(r.kinetic_energy);
    f(r.elastic_energy);
    f(r.inertial_number);
    f(r.largest_overlap);
    f(r.bulk_modulus);
    f(r.shear_modulus);
    f(r.constrained_modulus);
    f(r.time);
    f(r.step);
  }
};
using RecordSink = std::function<void(const LabRecord&)>;

struct StageSummary {
  std::uint64_t steps = 0;
  double peak_inertial_number = 0.0;  ///< largest I of the stage (isotropic: every step; loading: at records) [-]
  bool quasi_static = true;           ///< false when the inertial number exceeded the stage's limit
  double peak_overlap = 0.0;          ///< largest overlap / smaller radius of the stage, every step [-]
};

struct IsotropicSpec {
  double pressure = 5e5;     ///< p0, compression + [Pa]
  double tolerance = 0.01;   ///< every principal stress within this fraction of p0 [-]
  double unbalanced = 1e-3;  ///< unbalanced-force ratio below this [-]
  std::uint64_t max_steps = 2'000'000;
  double max_wall_speed = 0.0;  ///< [m/s]; 0 = 1e-4 x the box size per step
  /// Cap on I = edot d sqrt(rho / p), edot = max_k |dL_k/dt| / L_k over the moving axes and p the
  /// target pressure: the compression rate of walls and cell is at most I d^-1 sqrt(p / rho) [-]
  double max_inertial_number = 1e-3;
  double relaxation = 0.2;          ///< servo relaxation [-]
  double local_damping = 0.3;       ///< Cundall damping during the stage [-]
  double friction = -1.0;           ///< friction during preparation; < 0 keeps the material's
  std::uint64_t check_every = 100;  ///< steps between equilibrium checks

  /// The stage's parameters by name (engine/core/parameter.hpp); check_every is not one of them.
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.number("pressure", s.pressure, "Pa", Bound::above(0.0),
             "p0, the target of every principal stress (compression +)");
    v.number("tolerance", s.tolerance, "-", Bound::within(0.0, 1.0, "()"),
             "every principal stress within this fraction of the pressure");
    v.number("unbalanced", s.unbalanced, "-", Bound::above(0.0), "unbalanced-force ratio below this");
    v.count("max_steps", s.max_steps, 1, kMaxStageSteps, "steps at most: the realisation fails beyond");
    v.number("max_wall_speed", s.max_wall_speed, "m/s", Bound::at_least(0.0, " (0 = automatic)"),
             "speed limit of walls and cell faces (0 = 1e-4 of the box size per step)");
    v.number("max_inertial_number", s.max_inertial_number, "-",
             Bound::above(0.0, " (the cap on I = edot d sqrt(rho / p) while the cell compresses)"),
             "cap on I = edot d sqrt(rho / p) while the cell compresses, edot = max_k |dL_k/dt| / L_k over the moving "
             "axes, p the target pressure");
    v.number("relaxation", s.relaxation, "-", Bound::within(0.0, 1.0, "(]"),
             "servo gain: the fraction of the stress error removed per step at time_step_safety 0.2 (in time: per 0.2 "
             "of the stable time step; a step of another factor f removes relaxation x f / 0.2, at most all)");
    v.number("local_damping", s.local_damping, "-", Bound::within(0.0, 1.0, "[)"), "Cundall damping during the stage");
    v.number("friction", s.friction, "-", Bound::at_least(0.0, " (or -1: the material's)").or_value(-1.0),
             "friction of the spheres during preparation (-1 keeps the material's)");
  }
};

struct LoadingSpec {
  double axial_strain_rate = 0.0;            ///< nominal rate, constant wall speed [1/s]; 0 = the true rate
                                             ///< v_rel / H that keeps the inertial number at max_inertial_number
  double final_strain = 0.2;                 ///< axial strain at the end, cumulative since the first loading stage;
                                             ///< below the stage's start it unloads [-]
  std::optional<double> final_axial_stress;  ///< if set, the stage ends here instead, loading or unloading
                                             ///< towards it (compression +) [Pa]
  double record_every = 0.005;               ///< axial strain between records [-]
  double confining = 5e6;                    ///< sigma_3 of the triaxial test [Pa] (lateral servo)
  double max_inertial_number = 1e-3;         ///< the default rate keeps I at this value; above it the stage is flagged
  double local_damping = 0.0;                ///< Cundall damping during loading [-]
  double relaxation = 0.2;                   ///< lateral servo relaxation (triaxial) [-]
  std::optional<double> time_step_safety;    ///< this stage's factor of the stable step; absent: the simulation's [-]

  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.number("final_strain", s.final_strain, "-",
             Bound::within(-1.0, 1.0, "()", ": the axial strain since the first loading stage, compression +"),
             "axial strain where the leg ends, since the start of the first loading stage, cumulative; below the "
             "leg's start it unloads; not equal to the previous strain-ended leg's");
    v.optional("final_axial_stress", s.final_axial_stress, "Pa", Bound::at_least(0.0, " (compression +)"),
               "instead of final_strain: the leg ends when the axial boundary stress (the top and bottom walls' mean, "
               "or Love-Weber sigma_zz on a periodic z, checked every 10 steps) reaches it, loading if it is above "
               "the stress at the leg's start and unloading if below; the leg fails after an axial strain of 0.5 "
               "without reaching it");
    v.number("record_every", s.record_every, "-", Bound::above(0.0),
             "axial strain between records; at most the leg's range when that is known (|final_strain - the "
             "previous one|)");
    v.number("axial_strain_rate", s.axial_strain_rate, "1/s", Bound::at_least(0.0, " (0 = from max_inertial_number)"),
             "a nominal rate (constant wall speeds, relative to the height at the start of the first loading stage); "
             "0 = the true rate that keeps I = max_inertial_number as the stress changes (followed every 100 steps, "
             "changing by at most 0.1 % a step up and 1 % down, and never below 0.1 of the leg's start rate)");
    v.number("confining", s.confining, "Pa", Bound::above(0.0),
             "sigma_3 of the lateral walls or cell lengths (triaxial)");
    v.number("max_inertial_number", s.max_inertial_number, "-", Bound::above(0.0),
             "the default rate's inertial number, and the limit above which a stage is flagged");
    v.number("local_damping", s.local_damping, "-", Bound::within(0.0, 1.0, "[)"), "Cundall damping during loading");
    v.number("relaxation", s.relaxation, "-", Bound::within(0.0, 1.0, "(]"),
             "lateral servo gain (triaxial), as the isotropic stage's: per 0.2 of the stable time step");
    v.optional("time_step_safety", s.time_step_safety, "-", Bound::within(0.0, 1.0, "(]"),
               "this stage's fraction of the stable time step instead of simulation/time_step_safety (set at the "
               "stage's start; the servos' gain follows it, per unit of time); a later stage without it returns to "
               "simulation/time_step_safety; no effect with a fixed simulation/time_step");
  }
};

/// Small-strain stiffness at a series of isotropic pressures (periodic cell): at each, re-consolidate,
/// servo off, equilibrium, then two-sided strain probes +-a (volumetric, pure shear, axial). The
/// record at x = the pressure holds K, G and M. docs/PHYSICS.md, "Small-strain stiffness".
struct StiffnessSpec {
  std::vector<double> pressures;  ///< strictly ascending, at least 2 [Pa]
  double amplitude = 1e-6;        ///< a, the strain of one probe [-]
  /// Equilibrium before each measurement: the unbalanced-force ratio below this [-]. The stress
  /// noise of a relaxed state is of this order relative to p, against a probe's M a / p.
  double unbalanced = 1e-8;
  double local_damping = 0.9;           ///< Cundall damping while probing (not in the static answer) [-]
  std::uint64_t apply_steps = 100;      ///< steps over which an increment is applied
  std::uint64_t max_steps = 2'000'000;  ///< per relaxation
  IsotropicSpec consolidation;          ///< criteria of each re-consolidation (pressure set per point)
  /// false: during the probes every contact sticks (the elastic moduli of the contact network,
  /// Agnolin & Roux 2007); true: contacts slide at the material's friction [-]
  bool sliding = false;

  /// The scalar parameters by name; `pressures` is a list of its own (checked by the stage).
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.number("amplitude", s.amplitude, "-", Bound::within(0.0, 1e-3, "(]", ": a small-strain probe"),
             "the strain a of each two-sided probe");
    v.number("unbalanced", s.unbalanced, "-", Bound::above(0.0),
             "equilibrium before each measurement (the stress noise is of this order relative to p)");
    v.number("local_damping", s.local_damping, "-", Bound::within(0.0, 1.0, "[)"),
             "Cundall damping while probing (the static answer does not depend on it)");
    v.count("max_steps", s.max_steps, 1, kMaxStageSteps, "steps per relaxation and per re-consolidation");
    v.flag("sliding", s.sliding,
           "false: every contact sticks during the probes (elastic moduli); true: contacts slide at the material's "
           "friction");
  }
};

/// The loop state of an isotropic stage beyond what the simulation holds.
struct IsotropicCursor {
  double max_speed = 0.0;  ///< wall or cell speed limit [m/s]
  double wall_cap = 0.0;   ///< a wall axis' rate cap [1/s]
};
/// The loop state of a loading leg.
struct LoadingCursor {
  double rate = 0.0;        ///< the drive's rate now [1/s]
  double rate0 = 0.0;       ///< at the start of the leg [1/s]
  double target = 0.0;      ///< the rate the default drive moves towards (I = max_inertial_number) [1/s]
  double p_last = 0.0;      ///< mean stress at the last rate update [Pa]
  double dir = 0.0;         ///< +1 loads (compresses), -1 unloads [-]
  double edot = 0.0;        ///< the leg's true strain rate, compression + [1/s]
  double duration = 0.0;    ///< the longest the leg may take [s] (infinite for a stress-ended leg)
  double start_time = 0.0;  ///< [s]
  double grid_index = 0.0;  ///< k of the next record at grid origin + k record_every [-]
  std::uint64_t step = 0;   ///< steps of the leg so far
};
/// The loop state of a stiffness stage.
struct StiffnessCursor {
  std::size_t point = 0;  ///< the next pressure
};

/// Where a running stage is, at a point it can be resumed from (checkpoints).
struct StageCursor {
  int stage = -1;                 ///< index of the stage (-1: none running)
  std::uint64_t start_steps = 0;  ///< steps done when the stage began
  StageSummary summary;           ///< of the stage so far
  std::variant<std::monostate, IsotropicCursor, LoadingCursor, StiffnessCursor> state;  ///< the stage's own
};
using StageState = decltype(StageCursor::state);

class Laboratory {
 public:
  /// Walls use material `wall_material` (frictionless by default in the studies).
  Laboratory(Specimen specimen, CellKind cell, std::vector<Material> materials, Index wall_material, ContactModel model,
             SimulationConfig config);

  /// The overlap guard: a realisation fails when an overlap exceeds this fraction of the smaller
  /// radius (checked every step), in (0, 1] [-].
  void set_overlap_limit(double fraction);
  /// Largest overlap / smaller radius seen so far, every step of every stage [-].
  double peak_overlap() const noexcept { return peak_overlap_; }

  StageSummary isotropic(const IsotropicSpec& spec, const RecordSink& sink);
  StageSummary oedometer(const LoadingSpec& spec, const RecordSink& sink);
  StageSummary triaxial(const LoadingSpec& spec, const RecordSink& sink);
  StageSummary stiffness(const StiffnessSpec& spec, const RecordSink& sink);

  /// Checkpoints. `hook` is called at points a stage can be resumed from (every check round of
  /// the isotropic stage, every 100 steps of a loading leg, between the pressures of a stiffness
  /// stage); it may save() and may throw (Interrupted) to stop. While `interrupt` is set, a stage
  /// whose next such point is far (a stiffness stage between pressures) throws Interrupted at once.
  void set_safe_point(std::function<void()> hook, const std::atomic<bool>* interrupt);
  /// The laboratory and its running stage (call from the hook).
  void save(ArchiveWriter& a) const;
  /// Restores a save() of a laboratory built from the same input; the stage of `cursor().stage`
  /// then continues where it was saved when it is called again (earlier stages are skipped by
  /// the caller).
  void load(ArchiveReader& a);
  const StageCursor& cursor() const noexcept { return cursor_; }

  Simulation& simulation() noexcept { return *sim_; }
  /// The record of the current state (reference height and volume: the start of the first
  /// loading stage, or of the isotropic stage's end before it).
  LabRecord record(const std::string& stage, double nominal_strain, double strain_rate) const;
  double mean_diameter() const noexcept { return mean_diameter_; }

 private:
  /// The isotropic servo to spec.pressure; `resumable`: with safe points (the isotropic stage),
  /// `resumed`: continues cursor_.
  StageSummary consolidate(const IsotropicSpec& spec, const std::string& stage, bool resumable, bool resumed);
  void safe_point();
  /// Saves the running stage's cursor (begun at `start_steps`, `summary` so far, its own `state`)
  /// and calls the safe-point hook.
  void save_point(std::uint64_t start_steps, const StageSummary& summary, const StageState& state);
  /// The test materials with the spheres' friction replaced (the walls' kept).
  std::vector<Material> with_friction(double friction) const;
  template <class Archive, class Self>
  static void fields(Archive& a, Self& self);  // save() and load() after the simulation, one list
  /// Whether this call of a stage continues a loaded cursor (and takes it).
  bool resuming();
  void relax(const std::string& stage, double unbalanced, std::uint64_t max_steps, StageSummary& out);
  void strain_cell(const Vec3& target, std::uint64_t n, const std::string& stage, StageSummary& out);
  StageSummary axial_loading(const std::string& stage, const LoadingSpec& spec, const RecordSink& sink, bool triaxial);
  /// A leg's rate, direction, duration and first grid point, from the state at its start.
  LoadingCursor begin_leg(const std::string& stage, const LoadingSpec& spec, double start_strain) const;
  /// A leg at the default rate: the target rate that keeps I at the limit as the stress changes.
  void follow_stress(const LoadingSpec& spec, LoadingCursor& leg) const;
  Mat3 sample_stress() const;
  void reset_reference();
  void check_finite(const std::string& stage) const;
  /// One step with the overlap guard (throws RunFailure past the overlap limit).
  void step(const std::string& stage, StageSummary& summary);

  std::unique_ptr<Simulation> sim_;
  StageCursor cursor_;
  bool resume_ = false;         // the next stage call continues cursor_
  bool coarse_ = false;         // the running stage's safe points are far apart
  std::function<void()> hook_;  // checkpoints
  const std::atomic<bool>* interrupt_ = nullptr;
  CellKind cell_;
  std::vector<Material> base_materials_;
  double base_time_step_safety_ = 0.2;  // the simulation's factor, for the stages that do not set their own [-]
  double mean_diameter_ = 0.0;
  double density_ = 0.0;
  double height0_ = 0.0, volume0_ = 0.0;
  int stage_index_ = -1;          // index of the running stage
  bool loading_started_ = false;  // the strain reference is fixed at the first loading stage
  double strain_reached_ = 0.0;   // nominal cumulative strain at the end of the last loading stage [-]
  double grid_origin_ = 0.0;      // records at grid_origin_ + k record_every (0 after a stress-ended leg) [-]
  double overlap_limit_ = 0.25;   // [-]
  double peak_overlap_ = 0.0;     // [-]
  Index wall_material_ = 0;
  CellAxes axes_;  // each axis by its walls or the periodic length
};

}  // namespace sdem
