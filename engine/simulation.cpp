#include "engine/simulation.hpp"

#include "engine/contact/force_loop.hpp"
#include "engine/core/error.hpp"
#include "engine/measure/measure.hpp"
#include "engine/walls/servo.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>
#include <type_traits>

namespace sdem {

namespace {
constexpr std::size_t kGrain = 512;
}  // namespace

Simulation::Simulation(Particles particles, Domain domain, std::vector<Material> materials, ContactModel model,
                       SimulationConfig config, std::vector<Wall> walls)
    : config_(config), parallel_(std::make_unique<Parallel>(config.threads)) {
  state_.particles = std::move(particles);
  state_.domain = std::move(domain);
  state_.materials = std::move(materials);
  state_.model = std::move(model);
  state_.walls = std::move(walls);
  validate(state_);
  state_.material_pairs = PairTable(state_.materials);
  if (!(config_.local_damping >= 0.0 && config_.local_damping < 1.0))
    throw InputError("local_damping: must be in [0, 1) (got " + to_text(config_.local_damping) + ")");
  if (!(config_.time_step >= 0.0)) throw InputError("time_step: must be >= 0 s (0 = automatic)");
  if (!(config_.skin >= 0.0)) throw InputError("skin: must be >= 0 m (0 = automatic)");
  for (Vec3& x : state_.particles.position) state_.domain.wrap(x);
}

void Simulation::initialise() {
  contacts_.initialise(state_, config_.skin);
  initialised_ = true;
  contacts_.rebuild(state_, *parallel_, config_.reorder, config_.order_pairs_by_case);
  packed_.stale = true;
  evaluate_forces(false);
  if (config_.time_step > 0.0)
    set_time_step(config_.time_step);
  else
    state_.dt = automatic_time_step();
  update_servos();
}

TimeStepEstimate Simulation::time_step_estimate() { return sdem::time_step_estimate(state_); }

void Simulation::set_time_step(double dt) {
  if (!initialised_) {
    config_.time_step = dt;
    initialise();
    return;
  }
  const TimeStepEstimate e = sdem::time_step_estimate(state_);
  if (!(dt > 0.0) || dt > e.stable()) {
    throw InputError("time_step: " + to_text(dt) + " s is above the stable time step " + to_text(e.stable()) +
                     " s (Rayleigh " + to_text(e.rayleigh) + " s, stiffest contact " + to_text(e.contact) +
                     " s); use at most " + to_text(0.2 * e.stable()) + " s or 0 for automatic");
  }
  state_.dt = dt;
  config_.time_step = dt;  // fixed from now on
}

void Simulation::set_threads(int threads) {
  if (threads < 0) throw InputError("threads: must be >= 0 (0 = all cores; got " + std::to_string(threads) + ")");
  config_.threads = threads;
  if ((threads > 0 ? threads : std::max(1, tbb::info::default_concurrency())) == parallel_->threads()) return;
  parallel_ = std::make_unique<Parallel>(threads);  // the pair ranges are planned again for it
  packed_.stale = true;
}

void Simulation::set_local_damping(double lambda) {
  if (!(lambda >= 0.0 && lambda < 1.0))
    throw InputError("local_damping: must be in [0, 1) (got " + to_text(lambda) + ")");
  config_.local_damping = lambda;
}

double Simulation::automatic_time_step() const {
  return config_.time_step_safety * sdem::time_step_estimate(state_).stable();
}

void Simulation::set_time_step_safety(double safety, bool now) {
  if (!(safety > 0.0 && safety <= 1.0))
    throw InputError("time_step_safety: must be in (0, 1] (got " + to_text(safety) + ")");
  if (safety == config_.time_step_safety) return;
  config_.time_step_safety = safety;
  if (now && initialised_ && config_.time_step == 0.0) state_.dt = automatic_time_step();
}

void Simulation::set_friction(double friction) {
  if (!(friction >= 0.0)) throw InputError("friction: must be >= 0 (got " + to_text(friction) + ")");
  std::vector<Material> changed = state_.materials;
  for (Material& m : changed) m.friction = friction;
  set_materials(std::move(changed));
}

void Simulation::set_materials(std::vector<Material> materials) {
  if (materials.size() != state_.materials.size())
    throw InputError("materials: " + std::to_string(materials.size()) + " given, the simulation has " +
                     std::to_string(state_.materials.size()));
  for (std::size_t m = 0; m < materials.size(); ++m) check_parameters(materials[m], "materials/" + std::to_string(m));
  state_.materials = std::move(materials);
  state_.material_pairs = PairTable(state_.materials);
  // The law's per-pair terms depend on E*: refill them for the current pairs.
  if (initialised_) fill_pair_terms(state_, *parallel_);
}

template <class Archive, class Self>
void Simulation::fields(Archive& a, Self& self) {
  if constexpr (std::is_same_v<Archive, ArchiveWriter>)
    self.contacts_.save(a);
  else
    self.contacts_.load(a);
  a.value(self.config_.time_step);
  a.value(self.config_.local_damping);
  a.value(self.initialised_);
  a.vector(self.packed_.x);
  a.vector(self.packed_.v);
  a.vector(self.packed_.w);
  a.value(self.packed_.stale);
}

void Simulation::save(ArchiveWriter& a) const {
  sdem::save(a, state_);
  fields(a, *this);
}

void Simulation::load(ArchiveReader& a) {
  if (!initialised_) initialise();  // sizes the scratch, then everything is overwritten
  sdem::load(a, state_);
  fields(a, *this);
  packed_.invalidate_kick();
  shared_ = SharedSpheres{};  // planned again for the loaded contacts
}

void Simulation::set_strain_rate(const Vec3& rate) {
  for (int k = 0; k < 3; ++k) {
    if (rate[k] != 0.0 && !state_.domain.periodic[k])
      throw InputError(std::string("strain_rate/") + "xyz"[k] + ": the axis is not periodic");
  }
  state_.domain.strain_rate = rate;
}

std::size_t Simulation::find(Index id) const {
  for (std::size_t i = 0; i < state_.particles.size(); ++i) {
    if (state_.particles.id[i] == id) return i;
  }
  throw InputError("no particle with id " + std::to_string(id));
}

void Simulation::compute_forces() {
  if (!initialised_) {
    initialise();
    return;
  }
  evaluate_forces(false);
}

void Simulation::evaluate_forces(bool kick) {
  if (contacts_.needs_rebuild(state_)) {
    contacts_.rebuild(state_, *parallel_, config_.reorder, config_.order_pairs_by_case);
    packed_.stale = true;
  }
  State& s = state_;
  // The pair loop adds the forces to the spheres itself, one range of contacts per thread; the
  // spheres shared by two ranges are summed afterwards (SharedSpheres): the same terms in the
  // same order for any number of threads (bitwise identical).
  const int threads = parallel_->threads();
  // (A few dozen pairs per thread are not worth the split: one range, no shared spheres.)
  const bool ranged = threads > 1 && s.pairs.size() >= 64 * static_cast<std::size_t>(threads);
  if (ranged) plan_ranges();
  // The per-contact k and gamma only while a servo reads them.
  const bool servo =
      std::any_of(s.walls.begin(), s.walls.end(), [](const Wall& w) { return w.control == WallControl::stress; }) ||
      std::any_of(s.cell_servo.begin(), s.cell_servo.end(), [](const CellServo& c) { return c.active; });
  s.pairs.keep_columns(servo);
  Vec3 length = Vec3::Zero(), inv_length = Vec3::Zero(), rate = Vec3::Zero();
  for (int q = 0; q < 3; ++q) {
    if (s.domain.periodic[q]) {
      length[q] = s.domain.length[q];
      inv_length[q] = 1.0 / s.domain.length[q];
      rate[q] = s.domain.strain_rate[q];
    }
  }
  // pack() also zeroes the accumulators (the gather zeroes them after reading).
  if (!kick || packed_.stale || packed_.sums.size() != s.particles.size()) pack(s.particles, s.dt, packed_, *parallel_);
  const Particles& p = s.particles;
  const detail::PairKernel pk{packed_.x_data(),
                              packed_.v_data(),
                              packed_.w_data(),
                              p.material.data(),
                              length,
                              inv_length,
                              rate,
                              &s.material_pairs,
                              s.dt,
                              &s.pairs,
                              packed_.sums.data(),
                              ranged ? shared_.side.data() : nullptr,
                              ranged ? shared_.slot_of.data() : nullptr,
                              ranged ? shared_.records.data() : nullptr,
                              config_.track_overlap};
  const detail::WallKernel wk{p.position.data(),
                              p.velocity.data(),
                              p.angular_velocity.data(),
                              p.radius.data(),
                              p.mass.data(),
                              p.roughness.data(),
                              p.material.data(),
                              s.walls.data(),
                              &s.material_pairs,
                              s.dt,
                              &s.wall_pairs};
  // Each loop also returns its contacts' largest overlap / smaller radius (the overlap guard's
  // measure): a maximum, so the same value whatever the parts.
  double worst = 0.0;
  std::mutex worst_lock;
  auto fold = [&](double w) {
    const std::lock_guard<std::mutex> hold(worst_lock);
    worst = std::max(worst, w);
  };
  std::visit(
      [&](const auto& normal, const auto& rolling) {
        if (!ranged) {
          worst = pk.run(normal, rolling, 0, s.pairs.size());
        } else {
          // Range t on thread t, timed: the ranges follow the threads' speeds in the pair loop
          // (plan_ranges).
          parallel_->for_cuts(shared_.cut.data(),
                              [&](int, std::size_t b, std::size_t e) { fold(pk.run(normal, rolling, b, e)); });
          parallel_->observe(Parallel::Loop::pairs, shared_.cut.data());
        }
        if (s.wall_pairs.size() > 0)
          parallel_->for_range(s.wall_pairs.size(), kGrain,
                               [&](std::size_t b, std::size_t e) { fold(wk.run(normal, rolling, b, e)); });
      },
      s.model.normal, s.model.rolling);
  largest_overlap_ = config_.track_overlap ? worst : std::numeric_limits<double>::quiet_NaN();
  gather_forces(s, VerletSettings{config_.local_damping, config_.gravity}, kick, ranged ? &shared_ : nullptr, packed_,
                *parallel_);
}

void Simulation::plan_ranges() {
  const std::size_t n = state_.pairs.size(), lanes = static_cast<std::size_t>(simd::kLanes);
  const std::size_t threads = static_cast<std::size_t>(parallel_->threads());
  const bool current = shared_.current(contacts_.rebuilds(), n, threads);
  // The cuts follow the pair loop's shares (Parallel::for_cuts). A new plan costs about a step:
  // an existing one is kept for at least 32 steps, and then until a cut is more than 1/64 of a
  // range from where the shares put it. (Where the cuts are changes the time, not the results.)
  if (current && state_.steps < planned_at_ + 32) return;
  std::vector<std::size_t> cut(threads + 1);
  bool moved = !current;
  for (std::size_t t = 0; t <= threads; ++t) {
    cut[t] = parallel_->part_begin(Parallel::Loop::pairs, n, lanes, static_cast<int>(t));
    if (current)
      moved |= (cut[t] > shared_.cut[t] ? cut[t] - shared_.cut[t] : shared_.cut[t] - cut[t]) * 64 * threads > n;
  }
  if (!moved) return;
  plan_shared(state_, std::move(cut), contacts_.rebuilds(), shared_);
  planned_at_ = state_.steps;
}

// Servo control (walls/servo.hpp): the response of the contacts summed here, the laws there.
void Simulation::update_servos() {
  State& s = state_;
  // The servos' gain is per unit of time (walls/servo.hpp): under the automatic step dt is
  // time_step_safety x the stable estimate, so dt / the reference step is the ratio of the factors
  // (exactly 1 at the default 0.2). A fixed time step keeps the gain per step.
  const double gain_scale = config_.time_step == 0.0 ? config_.time_step_safety / kServoReferenceSafety : 1.0;
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    Wall& wall = s.walls[w];
    if (wall.control != WallControl::stress) continue;
    double k_sum = 0.0, gamma_sum = 0.0;
    for (std::size_t k = 0; k < s.wall_pairs.size(); ++k) {  // k and gamma of the last force evaluation
      if (s.wall_pairs.second[k] != w || s.wall_pairs.regime[k] == ContactCase::none) continue;
      k_sum += s.wall_pairs.stiffness[k];
      gamma_sum += s.wall_pairs.damping[k];
    }
    wall.velocity = servo_wall_velocity(wall, wall_stress(s, w), wall_area(s, w), k_sum, gamma_sum, s.dt, gain_scale);
  }
  if (std::none_of(s.cell_servo.begin(), s.cell_servo.end(), [](const CellServo& c) { return c.active; })) return;
  const CellLoad load = cell_load(s);  // one pass: Love-Weber stress and the axes' response
  const Mat3& sigma = load.stress;
  const CellResponse& response = load.response;
  for (int q = 0; q < 3; ++q) {
    const CellServo& servo = s.cell_servo[q];
    if (!servo.active || !s.domain.periodic[q]) continue;
    s.domain.strain_rate[q] = servo_cell_rate(servo, sigma(q, q), s.domain.strain_rate[q], response.stiffness[q],
                                              response.damping[q], s.dt, gain_scale);
  }
}

void Simulation::step() {
  if (!initialised_) initialise();
  contacts_.note_displacement(kick_drift(state_, VerletSettings{config_.local_damping, config_.gravity},
                                         contacts_.position_at_build(), contacts_.length_at_build(), packed_,
                                         *parallel_));
  evaluate_forces(true);
  update_servos();
  state_.time += state_.dt;
  ++state_.steps;
  // The automatic time step follows the contacts as they stiffen or soften (docs/PHYSICS.md, "Integration").
  if (config_.time_step == 0.0 && state_.steps % kTimeStepCheckEvery == 0) state_.dt = automatic_time_step();
}

void Simulation::run(std::uint64_t n) {
  for (std::uint64_t i = 0; i < n; ++i) step();
}

}  // namespace sdem
