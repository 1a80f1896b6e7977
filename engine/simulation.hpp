#pragma once
/// The orchestrator of one DEM run: it owns the State and advances it.
///   step() = kick/drift -> contact upkeep (rebuild when the skin is used up) -> force loops ->
///            gather and second kick -> servos
/// Results do not depend on the number of threads, bit for bit: every parallel loop writes
/// disjoint slots, and every sphere's sums run in contact order (SharedSpheres). No contact law is named here: the
/// laws are chosen by the ContactModel (contact/laws.hpp) and dispatched once per force loop.
#include "engine/core/parallel.hpp"
#include "engine/integrate/velocity_verlet.hpp"
#include "engine/neighbor/contact_update.hpp"
#include "engine/state.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace sdem {

/// Steps between re-evaluations of the automatic time step.
constexpr std::uint64_t kTimeStepCheckEvery = 100;

struct SimulationConfig {
  double time_step = 0.0;         ///< dt [s]; 0 = time_step_safety x the stable estimate, at the start and every
                                  ///< kTimeStepCheckEvery steps
  double time_step_safety = 0.2;  ///< fraction of the stable estimate used when dt = 0 [-]
  double skin = 0.0;              ///< Verlet skin [m]; 0 = 0.25 x the smallest radius
  Vec3 gravity = Vec3::Zero();    ///< body acceleration [m/s^2]
  double local_damping = 0.0;     ///< Cundall's non-viscous damping coefficient in [0, 1) [-]
  int threads = 1;                ///< worker threads inside this run; 0 = all cores
  bool reorder = true;            ///< sort particles by cell at each neighbour rebuild (locality)
  /// Order the sphere pairs by the law's case within blocks at each rebuild (case_order): the
  /// force loop then skips whole vectors out of reach and the rough law the cases no lane is in.
  /// Each contact's results are the same either way; the spheres' sums differ in round-off
  /// (their order). false: key order, for tests and benchmarks.
  bool order_pairs_by_case = true;
  /// Find max_relative_overlap() in the force loops (the laboratory's overlap guard reads it
  /// after every step). About 2 % of the benchmark step; `sdem bench`, which has no guard, turns
  /// it off. false: max_relative_overlap() is NaN.
  bool track_overlap = true;
};

class Simulation {
 public:
  /// Validates everything (InputError naming the field or particle) before anything runs.
  Simulation(Particles particles, Domain domain, std::vector<Material> materials, ContactModel model,
             SimulationConfig config, std::vector<Wall> walls = {});
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Advances one time step.
  void step();
  /// Advances n steps.
  void run(std::uint64_t n);
  /// Evaluates forces for the current state without moving anything (for measurements after
  /// set-up changes).
  void compute_forces();

  /// Everything measurements read (measure/measure.hpp takes it).
  const State& state() const noexcept { return state_; }

  const Particles& particles() const noexcept { return state_.particles; }
  /// Mutable access for set-up (velocities, positions). Call invalidate() after moving spheres.
  Particles& particles() noexcept { return state_.particles; }
  /// Internal index of the particle with user id `id` (particles are reordered for locality at
  /// neighbour rebuilds; ids are stable). Linear search.
  std::size_t find(Index id) const;
  /// Forces a neighbour rebuild and force evaluation before the next step.
  void invalidate() noexcept { contacts_.invalidate(); }

  const Domain& domain() const noexcept { return state_.domain; }
  /// Sets the strain rate of the periodic cell [1/s] (diagonal, periodic axes only).
  void set_strain_rate(const Vec3& rate);
  std::array<CellServo, 3>& cell_servo() noexcept { return state_.cell_servo; }

  std::vector<Wall>& walls() noexcept { return state_.walls; }
  const std::vector<Wall>& walls() const noexcept { return state_.walls; }
  /// Net force the particles exert on wall w [N].
  const Vec3& wall_force(std::size_t w) const { return state_.wall_force[w]; }

  const std::vector<Material>& materials() const noexcept { return state_.materials; }
  const PairTable& material_pairs() const noexcept { return state_.material_pairs; }
  const ContactModel& model() const noexcept { return state_.model; }
  const SimulationConfig& config() const noexcept { return config_; }
  const ContactSet& pair_contacts() const noexcept { return state_.pairs; }
  /// The largest overlap / smaller radius of the last force evaluation, sphere pairs and walls
  /// (0 if nothing overlaps): measure.hpp's max_relative_overlap(state()), bit for bit, found by
  /// the force loops as they go instead of a pass over the contacts (the laboratory's overlap
  /// guard reads it after every step). NaN without SimulationConfig::track_overlap.
  double max_relative_overlap() const noexcept { return largest_overlap_; }
  const ContactSet& wall_contacts() const noexcept { return state_.wall_pairs; }

  double time() const noexcept { return state_.time; }
  std::uint64_t steps_done() const noexcept { return state_.steps; }
  std::uint64_t rebuilds() const noexcept { return contacts_.rebuilds(); }
  double time_step() const noexcept { return state_.dt; }
  double skin() const noexcept { return contacts_.skin(); }
  /// Stable time step from the smallest particle and the stiffest current contact.
  TimeStepEstimate time_step_estimate();

  /// Sets dt [s]; refuses one above the stable estimate (InputError naming `time_step`).
  void set_time_step(double dt);
  void set_local_damping(double lambda);
  /// The fraction of the stable estimate that the automatic step uses from now on (a stage's
  /// own, docs/PHYSICS.md, "Time-step margin"); the servos' gain follows it. A new factor sets dt
  /// at once when `now` (a stage's start), else at the next re-evaluation (a resumed stage: dt
  /// comes from the checkpoint). The same factor changes nothing. No effect with a fixed step.
  void set_time_step_safety(double safety, bool now);
  /// The worker threads of the next steps (between two steps; 0 = all cores). The results do
  /// not depend on it, bit for bit: the scheduler lends a run's idle threads to its last
  /// realisations.
  void set_threads(int threads);
  int threads() const noexcept { return parallel_->threads(); }
  /// Sets friction of every material pair (preparation stages may differ from the test).
  void set_friction(double friction);
  /// Replaces the materials (same count; validated).
  void set_materials(std::vector<Material> materials);

  /// Everything the next steps depend on (checkpoints): the state, the contact upkeep, the packed
  /// copies and the time step setting. A simulation built from the same input and loaded
  /// continues bit for bit as the saved one would have.
  void save(ArchiveWriter& a) const;
  void load(ArchiveReader& a);

 private:
  template <class Archive, class Self>
  static void fields(Archive& a, Self& self);  // save() and load() after the state, one list
  void initialise();
  void evaluate_forces(bool kick);
  void update_servos();
  /// dt of the automatic step: time_step_safety x the stable estimate of the current state [s].
  double automatic_time_step() const;
  void plan_ranges();  // the pair ranges of several threads at the threads' shares

  State state_;
  SimulationConfig config_;
  ContactUpdate contacts_;
  PackedParticles packed_;
  SharedSpheres shared_;          ///< the pair ranges of several threads
  std::uint64_t planned_at_ = 0;  ///< the step at which shared_ was planned
  double largest_overlap_ = 0.0;  ///< max_relative_overlap() of the last force evaluation [-]
  std::unique_ptr<Parallel> parallel_;
  bool initialised_ = false;
};

}  // namespace sdem
