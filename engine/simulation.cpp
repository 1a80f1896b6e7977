#include "engine/simulation.hpp"

#include "engine/contact/resolve.hpp"
#include "engine/core/error.hpp"
#include "engine/measure/measure.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <limits>
#include <sstream>
#include <string>

namespace sdem {

struct Simulation::Parallel {
  explicit Parallel(int threads) : arena(threads > 0 ? threads : tbb::task_arena::automatic) {}
  tbb::task_arena arena;

  template <class F>
  void for_range(std::size_t n, std::size_t grain, F&& body) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                        [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); },
                        tbb::static_partitioner());
    });
  }
};

namespace {

constexpr std::size_t kGrain = 512;

// Cundall's local damping: each component of F reduced by lambda |F_q| against the velocity.
inline Vec3 local_damping(const Vec3& f, const Vec3& v, double lambda) {
  Vec3 out = f;
  for (int q = 0; q < 3; ++q) {
    if (v[q] > 0.0) out[q] -= lambda * std::abs(f[q]);
    else if (v[q] < 0.0) out[q] += lambda * std::abs(f[q]);
  }
  return out;
}


}  // namespace

Simulation::Simulation(Particles particles, Domain domain, std::vector<Material> materials,
                       ContactModel model, SimulationConfig config, std::vector<Wall> walls)
    : particles_(std::move(particles)),
      domain_(std::move(domain)),
      materials_(std::move(materials)),
      model_(std::move(model)),
      config_(config),
      walls_(std::move(walls)),
      parallel_(std::make_unique<Parallel>(config.threads)) {
  if (materials_.empty()) throw InputError("materials: at least one material is required");
  for (std::size_t m = 0; m < materials_.size(); ++m) {
    validate(materials_[m], "materials/" + std::to_string(m));
  }
  pairs_table_ = PairTable(materials_);
  std::visit([this](auto& law) { law.prepare(pairs_table_); }, model_.normal);
  const std::size_t n = particles_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::string where = "particle " + std::to_string(particles_.id[i]);
    if (!(particles_.radius[i] > 0.0) || !std::isfinite(particles_.radius[i]))
      throw InputError(where + ": radius must be > 0 m (got " + to_text(particles_.radius[i]) + ")");
    if (!(particles_.mass[i] > 0.0) || !std::isfinite(particles_.mass[i]))
      throw InputError(where + ": mass must be > 0 kg (got " + to_text(particles_.mass[i]) +
                       "); check the material density");
    if (!(particles_.roughness[i] >= 0.0))
      throw InputError(where + ": roughness must be >= 0 m (got " + to_text(particles_.roughness[i]) + ")");
    if (particles_.material[i] >= materials_.size())
      throw InputError(where + ": material index " + std::to_string(particles_.material[i]) +
                       " is undefined (" + std::to_string(materials_.size()) + " materials)");
    if (!particles_.position[i].allFinite())
      throw InputError(where + ": position is not finite");
  }
  for (int k = 0; k < 3; ++k) {
    if (domain_.periodic[k] && !(domain_.length[k] > 0.0))
      throw InputError(std::string("domain/length/") + "xyz"[k] + ": must be > 0 m on a periodic axis");
  }
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const Wall& wall = walls_[w];
    const std::string where = "walls/" + std::to_string(w);
    if (wall.axis < 0 || wall.axis > 2) throw InputError(where + "/axis: must be 0, 1 or 2");
    if (wall.normal_sign != 1 && wall.normal_sign != -1)
      throw InputError(where + "/normal_sign: must be +1 or -1");
    if (domain_.periodic[wall.axis])
      throw InputError(where + "/axis: a wall cannot lie across a periodic axis");
    if (wall.material >= materials_.size()) throw InputError(where + "/material: undefined material");
    if (!(wall.roughness >= 0.0)) throw InputError(where + "/roughness: must be >= 0 m");
    if (!(wall.max_speed > 0.0)) throw InputError(where + "/max_speed: must be > 0 m/s");
  }
  if (!(config_.local_damping >= 0.0 && config_.local_damping < 1.0))
    throw InputError("local_damping: must be in [0, 1) (got " + to_text(config_.local_damping) + ")");
  if (!(config_.time_step >= 0.0)) throw InputError("time_step: must be >= 0 s (0 = automatic)");
  if (!(config_.skin >= 0.0)) throw InputError("skin: must be >= 0 m (0 = automatic)");
  for (std::size_t i = 0; i < n; ++i) domain_.wrap(particles_.position[i]);
}

Simulation::~Simulation() = default;

void Simulation::initialise() {
  double r_min = std::numeric_limits<double>::max(), r_max = 0.0, s_max = 0.0;
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    r_min = std::min(r_min, particles_.radius[i]);
    r_max = std::max(r_max, particles_.radius[i]);
    s_max = std::max(s_max, particles_.roughness[i]);
  }
  if (particles_.size() == 0) r_min = r_max = 0.0;
  skin_ = config_.skin > 0.0 ? config_.skin : 0.25 * r_min;
  max_cutoff_ = 2.0 * r_max + model_.reach(std::sqrt(2.0) * s_max) + skin_;
  initialised_ = true;
  rebuild();
  compute_forces();
  if (config_.time_step > 0.0) {
    set_time_step(config_.time_step);
  } else {
    const TimeStepEstimate e = time_step_estimate();
    dt_ = config_.time_step_safety * e.stable();
  }
  update_servos();
}

TimeStepEstimate Simulation::time_step_estimate() {
  TimeStepEstimate e{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    const Material& m = materials_[particles_.material[i]];
    const double g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
    const double t = kPi * particles_.radius[i] * std::sqrt(m.density / g) /
                     (0.1631 * m.poisson_ratio + 0.8766);
    e.rayleigh = std::min(e.rayleigh, t);
  }
  auto contact = [&](const ContactConstants& c, double overlap) {
    const double k = normal_response(c, overlap).stiffness;
    if (k > 0.0) e.contact = std::min(e.contact, 2.0 * std::sqrt(c.effective_mass / k));
  };
  for (std::size_t k = 0; k < pairs_.size(); ++k)
    if (pairs_.regime[k] != ContactCase::none) contact(pair_constants(pairs_.first[k], pairs_.second[k]), pairs_.overlap[k]);
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k)
    if (wall_pairs_.regime[k] != ContactCase::none) contact(wall_constants(wall_pairs_.first[k], wall_pairs_.second[k]), wall_pairs_.overlap[k]);
  return e;
}

void Simulation::set_time_step(double dt) {
  if (!initialised_) {
    config_.time_step = dt;
    initialise();
    return;
  }
  const TimeStepEstimate e = time_step_estimate();
  if (!(dt > 0.0) || dt > e.stable()) {
    throw InputError("time_step: " + to_text(dt) + " s is above the stable time step " + to_text(e.stable()) +
                     " s (Rayleigh " + to_text(e.rayleigh) + " s, stiffest contact " + to_text(e.contact) +
                     " s); use at most " + to_text(0.2 * e.stable()) + " s or 0 for automatic");
  }
  dt_ = dt;
}

void Simulation::set_local_damping(double lambda) {
  if (!(lambda >= 0.0 && lambda < 1.0))
    throw InputError("local_damping: must be in [0, 1) (got " + to_text(lambda) + ")");
  config_.local_damping = lambda;
}

void Simulation::set_friction(double friction) {
  if (!(friction >= 0.0)) throw InputError("friction: must be >= 0 (got " + to_text(friction) + ")");
  std::vector<Material> changed = materials_;
  for (Material& m : changed) m.friction = friction;
  set_materials(std::move(changed));
}

void Simulation::set_materials(std::vector<Material> materials) {
  if (materials.size() != materials_.size())
    throw InputError("materials: " + std::to_string(materials.size()) + " given, the simulation has " +
                     std::to_string(materials_.size()));
  for (std::size_t m = 0; m < materials.size(); ++m) validate(materials[m], "materials/" + std::to_string(m));
  materials_ = std::move(materials);
  pairs_table_ = PairTable(materials_);
  std::visit([this](auto& law) { law.prepare(pairs_table_); }, model_.normal);
}

void Simulation::set_strain_rate(const Vec3& rate) {
  for (int k = 0; k < 3; ++k) {
    if (rate[k] != 0.0 && !domain_.periodic[k])
      throw InputError(std::string("strain_rate/") + "xyz"[k] + ": the axis is not periodic");
  }
  domain_.strain_rate = rate;
}

// ---------------------------------------------------------------------------------------------
// Neighbour lists

double Simulation::wall_cutoff_reach(std::size_t p, std::size_t w) const {
  const double s = particles_.roughness[p], sw = walls_[w].roughness;
  return model_.reach(std::sqrt(s * s + sw * sw));
}

bool Simulation::needs_rebuild() const {
  if (needs_rebuild_) return true;
  const double u = std::sqrt(max_displacement2_);
  double strain = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (domain_.periodic[k])
      strain = std::max(strain, std::abs(domain_.length[k] / length_at_build_[k] - 1.0));
  }
  if (2.0 * u + strain * max_cutoff_ >= skin_) return true;
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    if (u + std::abs(walls_[w].position - wall_at_build_[w]) >= skin_) return true;
  }
  return false;
}

void Simulation::rebuild() {
  // Reorder for locality at the first build and then every kReorderInterval builds: spheres move
  // little between builds, and the sort costs about as much as the build itself.
  constexpr std::uint64_t kReorderInterval = 16;
  packed_stale_ = true;
  if (config_.reorder && rebuilds_ % kReorderInterval == 0)
    reorder(spatial_order(particles_.position, domain_, max_cutoff_));
  rebuild_pairs();
  rebuild_wall_pairs();
  build_incidence();
  position_at_build_ = particles_.position;
  length_at_build_ = domain_.length;
  wall_at_build_.resize(walls_.size());
  for (std::size_t w = 0; w < walls_.size(); ++w) wall_at_build_[w] = walls_[w].position;
  max_displacement2_ = 0.0;
  needs_rebuild_ = false;
  ++rebuilds_;
}

namespace {

template <class T>
void permute(std::vector<T>& v, const std::vector<Index>& order) {
  if (v.empty()) return;
  std::vector<T> out(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) out[i] = v[order[i]];
  v = std::move(out);
}

void permute(Vec3Column& c, const std::vector<Index>& order) {
  permute(c.x, order);
  permute(c.y, order);
  permute(c.z, order);
}

// Re-keys a contact set after particles were renumbered (old index p -> new index_of[p]); keeps
// it sorted by (first, second). For sphere pairs whose order flips, the history changes sign:
// it is stored as the elastic tangential force on the first sphere from the second.
void rekey(ContactSet& c, const std::vector<Index>& index_of, bool pairs) {
  const std::size_t n = c.size();
  for (std::size_t k = 0; k < n; ++k) {
    Index a = index_of[c.first[k]];
    Index b = pairs ? index_of[c.second[k]] : c.second[k];
    if (pairs && a > b) {
      std::swap(a, b);
      c.tangential.set(k, -c.tangential[k]);
      if (!c.rolling.empty()) c.rolling.set(k, -c.rolling[k]);
      c.force.set(k, -c.force[k]);
      // n and F_t both flip sign: the moment n x F_t is unchanged.
      if (!c.rolling_torque.empty()) c.rolling_torque.set(k, -c.rolling_torque[k]);
    }
    c.first[k] = a;
    c.second[k] = b;
  }
  std::vector<Index> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<Index>(k);
  std::sort(order.begin(), order.end(), [&](Index i, Index j) {
    return c.first[i] < c.first[j] || (c.first[i] == c.first[j] && c.second[i] < c.second[j]);
  });
  permute(c.first, order);
  permute(c.second, order);
  permute(c.tangential, order);
  permute(c.tangential_stiffness, order);
  permute(c.rolling, order);
  permute(c.force, order);
  permute(c.moment, order);
  permute(c.rolling_torque, order);
  permute(c.overlap, order);
  permute(c.regime, order);
}

}  // namespace

void Simulation::reorder(const std::vector<Index>& order) {
  bool identity = true;
  for (std::size_t i = 0; i < order.size() && identity; ++i) identity = order[i] == i;
  if (identity) return;
  Particles& p = particles_;
  permute(p.position, order);
  permute(p.velocity, order);
  permute(p.angular_velocity, order);
  permute(p.force, order);
  permute(p.torque, order);
  permute(p.radius, order);
  permute(p.mass, order);
  permute(p.inertia, order);
  permute(p.roughness, order);
  permute(p.material, order);
  permute(p.id, order);
  std::vector<Index> index_of(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) index_of[order[i]] = static_cast<Index>(i);
  rekey(pairs_, index_of, true);
  rekey(wall_pairs_, index_of, false);
}

std::size_t Simulation::find(Index id) const {
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    if (particles_.id[i] == id) return i;
  }
  throw InputError("no particle with id " + std::to_string(id));
}

namespace {

// Moves history of pairs that survive a rebuild: both lists are sorted by (first, second).
void carry_history(const ContactSet& old, ContactSet& now) {
  std::size_t i = 0;
  const bool rolling = !now.rolling.empty() && !old.rolling.empty();
  for (std::size_t k = 0; k < now.size(); ++k) {
    while (i < old.size() && (old.first[i] < now.first[k] ||
                              (old.first[i] == now.first[k] && old.second[i] < now.second[k])))
      ++i;
    if (i < old.size() && old.first[i] == now.first[k] && old.second[i] == now.second[k]) {
      now.tangential.set(k, old.tangential[i]);
      now.tangential_stiffness[k] = old.tangential_stiffness[i];
      now.force.set(k, old.force[i]);
      now.moment.set(k, old.moment[i]);
      now.overlap[k] = old.overlap[i];
      now.regime[k] = old.regime[i];
      if (rolling) {
        now.rolling.set(k, old.rolling[i]);
        now.rolling_torque.set(k, old.rolling_torque[i]);
      }
    }
  }
}

void clear_slot(ContactSet& c, std::size_t k) {
  c.tangential.set(k, Vec3::Zero());
  c.tangential_stiffness[k] = 0.0;
  c.force.set(k, Vec3::Zero());
  c.moment.set(k, Vec3::Zero());
  c.overlap[k] = 0.0;
  c.regime[k] = ContactCase::none;
  if (!c.rolling.empty()) {
    c.rolling.set(k, Vec3::Zero());
    c.rolling_torque.set(k, Vec3::Zero());
  }
}

double pair_mu(const PairProperties& pp, double sigma, double reff) {
  // eq. 18: mu = 8/3 sigma N sqrt(2 R beta) when the asperity statistics are given.
  if (pp.asperity_density > 0.0)
    return 8.0 / 3.0 * sigma * pp.asperity_density * std::sqrt(2.0 * reff * pp.asperity_radius);
  return pp.gw_mu;
}

}  // namespace

void Simulation::rebuild_pairs() {
  const auto& r = particles_.radius;
  const auto& s = particles_.roughness;
  neighbors_.build(particles_.position, domain_, max_cutoff_, [&](Index a, Index b) {
    return r[a] + r[b] + model_.reach(std::sqrt(s[a] * s[a] + s[b] * s[b])) + skin_;
  });
  ContactSet fresh;
  const std::size_t n = neighbors_.size();
  fresh.resize(n, model_.has_rolling());
  parallel_->for_range(n, 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      fresh.first[k] = neighbors_.first()[k];
      fresh.second[k] = neighbors_.second()[k];
      clear_slot(fresh, k);
    }
  });
  carry_history(pairs_, fresh);
  pairs_ = std::move(fresh);
  cache_pair_terms();
}

void Simulation::cache_pair_terms() {
  const bool rough = std::visit([](const auto& law) { return std::decay_t<decltype(law)>::kUsesRoughness; },
                                model_.normal);
  const std::size_t n = pairs_.size();
  if (!rough) {
    pairs_.all_rough = false;
    pairs_.roughness.clear();
    pairs_.inv_roughness.clear();
    pairs_.sigma_stiffness.clear();
    return;
  }
  const RoughGwNormal* law_checks_mu = nullptr;
  if (const auto* rough_law = std::get_if<RoughGwNormal>(&model_.normal); rough_law && !rough_law->fixed())
    law_checks_mu = rough_law;
  pairs_.roughness.resize(n);
  pairs_.inv_roughness.resize(n);
  pairs_.sigma_stiffness.resize(n);
  bool all_rough = true;
  for (std::size_t i = 0; i < particles_.size() && all_rough; ++i) all_rough = particles_.roughness[i] > 0.0;
  pairs_.all_rough = all_rough;
  parallel_->for_range(n, 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      const ContactConstants c = pair_constants(pairs_.first[k], pairs_.second[k]);
      pairs_.roughness[k] = c.roughness;
      if (c.roughness > 0.0 && law_checks_mu) law_checks_mu->check_pair_mu(c.mu, c.roughness, c.effective_radius);
      RoughGwNormal::pair_terms(c.roughness, c.effective_radius,
                                pairs_table_[c.properties].effective_modulus, pairs_.inv_roughness[k],
                                pairs_.sigma_stiffness[k]);
    }
  });
}

void Simulation::rebuild_wall_pairs() {
  ContactSet fresh;
  const std::size_t n = particles_.size();
  std::vector<Index> p_list, w_list;
  wall_start_.assign(n + 1, 0);
  for (std::size_t p = 0; p < n; ++p) {
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      const Wall& wall = walls_[w];
      const double gap = wall.normal_sign * (particles_.position[p][wall.axis] - wall.position) -
                         particles_.radius[p];
      if (gap < wall_cutoff_reach(p, w) + skin_) {
        p_list.push_back(static_cast<Index>(p));
        w_list.push_back(static_cast<Index>(w));
      }
    }
    wall_start_[p + 1] = static_cast<Index>(p_list.size());
  }
  fresh.resize(p_list.size(), model_.has_rolling());
  for (std::size_t k = 0; k < p_list.size(); ++k) {
    fresh.first[k] = p_list[k];
    fresh.second[k] = w_list[k];
    clear_slot(fresh, k);
  }
  carry_history(wall_pairs_, fresh);
  wall_pairs_ = std::move(fresh);
}

ContactConstants Simulation::pair_constants(Index a, Index b) const {
  const Particles& p = particles_;
  ContactConstants c{};
  c.effective_radius = p.radius[a] * p.radius[b] / (p.radius[a] + p.radius[b]);
  c.effective_mass = p.mass[a] * p.mass[b] / (p.mass[a] + p.mass[b]);
  c.roughness = std::sqrt(p.roughness[a] * p.roughness[a] + p.roughness[b] * p.roughness[b]);
  c.properties = p.material[a] * pairs_table_.count() + p.material[b];
  c.mu = pair_mu(pairs_table_[c.properties], c.roughness, c.effective_radius);
  c.reach = model_.reach(c.roughness);
  return c;
}

ContactConstants Simulation::wall_constants(Index p, Index w) const {
  const Particles& q = particles_;
  ContactConstants c{};
  c.effective_radius = q.radius[p];
  c.effective_mass = q.mass[p];
  const double sw = walls_[w].roughness;
  c.roughness = std::sqrt(q.roughness[p] * q.roughness[p] + sw * sw);
  c.properties = q.material[p] * pairs_table_.count() + walls_[w].material;
  c.mu = pair_mu(pairs_table_[c.properties], c.roughness, c.effective_radius);
  c.reach = model_.reach(c.roughness);
  return c;
}

NormalResult Simulation::normal_response(const ContactConstants& c, double overlap) const {
  const double e = pairs_table_[c.properties].effective_modulus;
  return std::visit(
      [&](const auto& law) {
        return law.evaluate(NormalKinematics{overlap, c.effective_radius, e, c.roughness, c.mu});
      },
      model_.normal);
}

double Simulation::damping_coefficient(const ContactConstants& c, double stiffness) const {
  return pairs_table_[c.properties].damping_ratio * std::sqrt(c.effective_mass * stiffness);
}

Vec3 Simulation::pair_normal(std::size_t k) const {
  const Vec3 d = domain_.minimum_image(particles_.position[pairs_.first[k]] -
                                       particles_.position[pairs_.second[k]]);
  return d.normalized();
}

Vec3 Simulation::wall_normal(std::size_t k) const {
  const Wall& w = walls_[wall_pairs_.second[k]];
  Vec3 n = Vec3::Zero();
  n[w.axis] = w.normal_sign;
  return n;
}

void Simulation::build_incidence() {
  const std::size_t n = particles_.size();
  incident_start_.assign(n + 1, 0);
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    ++incident_start_[pairs_.first[k] + 1];
    ++incident_start_[pairs_.second[k] + 1];
  }
  for (std::size_t p = 0; p < n; ++p) incident_start_[p + 1] += incident_start_[p];
  incident_.resize(2 * pairs_.size());
  std::vector<Index> fill(incident_start_.begin(), incident_start_.end() - 1);
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    incident_[fill[pairs_.first[k]]++] = static_cast<Index>(2 * k);
    incident_[fill[pairs_.second[k]]++] = static_cast<Index>(2 * k + 1);
  }
}

// ---------------------------------------------------------------------------------------------
// Forces

namespace {

// Loads and stores of one lane (T = double) or simd::kLanes lanes (T = simd::Real).
template <class T>
inline constexpr int kLanesOf = std::is_same_v<T, double> ? 1 : simd::kLanes;

template <class T>
SDEM_ALWAYS_INLINE T gather(const double* base, const Index* idx, int stride, int offset) noexcept {
  if constexpr (std::is_same_v<T, double>) {
    return base[static_cast<std::size_t>(idx[0]) * stride + offset];
  } else {
    T r;
    for (int i = 0; i < simd::kLanes; ++i) r[i] = base[static_cast<std::size_t>(idx[i]) * stride + offset];
    return r;
  }
}

template <class T>
inline T load(const double* p) noexcept {
  if constexpr (std::is_same_v<T, double>) {
    return *p;
  } else {
    T r;
    std::memcpy(&r, p, sizeof(T));
    return r;
  }
}

template <class T>
inline void store(double* p, const T& v) noexcept {
  if constexpr (std::is_same_v<T, double>) *p = v;
  else std::memcpy(p, &v, sizeof(T));
}

// Four fields of the spheres idx[0..lanes) from 32-byte records: one load per lane and a 4x4
// transpose (GCC vector shuffles).
template <class T>
SDEM_ALWAYS_INLINE void gather4(const double* base, const Index* idx, T& a, T& b, T& c, T& d) noexcept {
  if constexpr (std::is_same_v<T, double>) {
    const double* q = base + 4 * static_cast<std::size_t>(idx[0]);
    a = q[0];
    b = q[1];
    c = q[2];
    d = q[3];
  } else {
    static_assert(simd::kLanes == 4);
    using M = simd::Mask;
    simd::Real r0, r1, r2, r3;
    std::memcpy(&r0, base + 4 * static_cast<std::size_t>(idx[0]), sizeof r0);
    std::memcpy(&r1, base + 4 * static_cast<std::size_t>(idx[1]), sizeof r1);
    std::memcpy(&r2, base + 4 * static_cast<std::size_t>(idx[2]), sizeof r2);
    std::memcpy(&r3, base + 4 * static_cast<std::size_t>(idx[3]), sizeof r3);
    const simd::Real t0 = __builtin_shuffle(r0, r1, M{0, 4, 2, 6}), t1 = __builtin_shuffle(r0, r1, M{1, 5, 3, 7});
    const simd::Real t2 = __builtin_shuffle(r2, r3, M{0, 4, 2, 6}), t3 = __builtin_shuffle(r2, r3, M{1, 5, 3, 7});
    a = __builtin_shuffle(t0, t2, M{0, 1, 4, 5});
    c = __builtin_shuffle(t0, t2, M{2, 3, 6, 7});
    b = __builtin_shuffle(t1, t3, M{0, 1, 4, 5});
    d = __builtin_shuffle(t1, t3, M{2, 3, 6, 7});
  }
}

template <class T>
inline V3<T> load3(const Vec3Column& c, std::size_t k) noexcept {
  return {load<T>(c.x.data() + k), load<T>(c.y.data() + k), load<T>(c.z.data() + k)};
}
template <class T>
inline void store3(Vec3Column& c, std::size_t k, const V3<T>& v) noexcept {
  store<T>(c.x.data() + k, v.x);
  store<T>(c.y.data() + k, v.y);
  store<T>(c.z.data() + k, v.z);
}

template <class T>
inline detail::PairParams<T> gather_params(const PairTable& table, const Index* prop) noexcept {
  const double* base = &table[0].effective_modulus;
  constexpr int stride = sizeof(PairProperties) / sizeof(double);
  static_assert(sizeof(PairProperties) % sizeof(double) == 0);
  auto field = [&](const double PairProperties::*member) {
    const int offset = static_cast<int>(&(table[0].*member) - base);
    return gather<T>(base, prop, stride, offset);
  };
  return {field(&PairProperties::effective_modulus), field(&PairProperties::effective_shear_modulus),
          field(&PairProperties::friction), field(&PairProperties::damping_ratio),
          field(&PairProperties::rolling_friction)};
}

// Minimum image of a separation d in (-L, L) along a periodic axis (positions are wrapped into
// the cell); L = inv_L = 0 on other axes.
template <class T>
inline T minimum_image(const T& d, double length, double inv_length) noexcept {
  const T t = d * inv_length;
  const T shift = select(t > 0.5, constant<T>(1.0), select(t < -0.5, constant<T>(-1.0), constant<T>(0.0)));
  return d - length * shift;
}

struct PairKernel {
  const double* qx;  // Simulation::Quad records as doubles, stride 4: (x, y, z, r), (v, m), (w, 0)
  const double* qv;
  const double* qw;
  const Index* material;
  Vec3 length;      // periodic lengths, 0 on other axes
  Vec3 inv_length;  // 1/L, 0 on other axes
  Vec3 strain_rate;
  const PairTable* table;
  double dt;
  ContactSet* c;
  // Direct accumulation (one thread): forces and torques are added to the spheres here, in
  // contact order, which is the order of the gather: the same additions, the same bits.
  Vec3* force_out;
  Vec3* torque_out;

  // Contacts k .. k + lanes - 1.
  template <class T, class Normal, class Rolling>
  void lanes(const Normal& law, std::size_t k) const noexcept {
    ContactSet& s = *c;
    const Index* ia = s.first.data() + k;
    const Index* ib = s.second.data() + k;
    const double* px = qx;
    const double* pv = qv;
    const double* pw = qw;
    V3<T> xa, xb, va, vb, wa, wb;
    T ra, rb, ma, mb, unused;
    gather4<T>(px, ia, xa.x, xa.y, xa.z, ra);
    gather4<T>(px, ib, xb.x, xb.y, xb.z, rb);
    gather4<T>(pv, ia, va.x, va.y, va.z, ma);
    gather4<T>(pv, ib, vb.x, vb.y, vb.z, mb);
    gather4<T>(pw, ia, wa.x, wa.y, wa.z, unused);
    gather4<T>(pw, ib, wb.x, wb.y, wb.z, unused);
    const V3<T> d{minimum_image(xa.x - xb.x, length[0], inv_length[0]),
                  minimum_image(xa.y - xb.y, length[1], inv_length[1]),
                  minimum_image(xa.z - xb.z, length[2], inv_length[2])};
    const T reff = ra * rb / (ra + rb);
    const T meff = ma * mb / (ma + mb);
    detail::PairParams<T> params;
    if (table->count() == 1) {
      const PairProperties& pp = (*table)[0];
      params = {constant<T>(pp.effective_modulus), constant<T>(pp.effective_shear_modulus),
                constant<T>(pp.friction), constant<T>(pp.damping_ratio),
                constant<T>(pp.rolling_friction)};
    } else {
      Index prop[simd::kLanes];
      for (int i = 0; i < kLanesOf<T>; ++i) prop[i] = material[ia[i]] * table->count() + material[ib[i]];
      params = gather_params<T>(*table, prop);
    }
    T sig = constant<T>(0.0), mu = constant<T>(0.0), reach = constant<T>(0.0);
    T inv_sig = constant<T>(0.0), sig_stiff = constant<T>(0.0);
    if constexpr (Normal::kUsesRoughness) {
      sig = load<T>(s.roughness.data() + k);
      inv_sig = load<T>(s.inv_roughness.data() + k);
      sig_stiff = load<T>(s.sigma_stiffness.data() + k);
      mu = law.template pair_mu<T>(sig, reff);
      reach = law.template reach_t<T>(sig);
    }
    const T dist = vsqrt(d.squared_norm());
    const T overlap = ra + rb - dist;
    // Out of reach: hand the law a gap beyond its reach, so that it returns regime none.
    const T law_overlap = select(overlap > -reach, overlap, -reach - 1.0);
    const V3<T> n = d * (1.0 / vmax(dist, constant<T>(1e-300)));
    const T la = ra - 0.5 * overlap, lb = rb - 0.5 * overlap;
    const V3<T> rate{strain_rate[0] * d.x, strain_rate[1] * d.y, strain_rate[2] * d.z};
    const V3<T> vc = va - vb + rate - (la * wa + lb * wb).cross(n);
    V3<T> spring = load3<T>(s.tangential, k);
    T spring_stiffness = load<T>(s.tangential_stiffness.data() + k);
    V3<T> theta = V3<T>::zero();
    if constexpr (Rolling::kHasHistory) theta = load3<T>(s.rolling, k);
    const detail::Resolved<T> res = detail::resolve<Normal, Rolling, T>(
        law, n, law_overlap, vc, wa - wb, reff, meff, sig, mu, params, dt, spring, spring_stiffness, theta, inv_sig,
        sig_stiff, Normal::kUsesRoughness, s.all_rough);
    store3<T>(s.tangential, k, spring);
    store<T>(s.tangential_stiffness.data() + k, spring_stiffness);
    store3<T>(s.force, k, res.force);
    const V3<T> moment = n.cross(res.tangential);
    if constexpr (Rolling::kHasHistory) {
      store3<T>(s.rolling, k, theta);
      store3<T>(s.rolling_torque, k, res.rolling_torque);
    }
    store<T>(s.overlap.data() + k, overlap);
    if (force_out == nullptr) {
      store3<T>(s.moment, k, moment);
    } else {
      for (int i = 0; i < kLanesOf<T>; ++i) {
        auto lane = [i](const T& v) {
          if constexpr (std::is_same_v<T, double>) return v;
          else return v[i];
        };
        const Vec3 f(lane(res.force.x), lane(res.force.y), lane(res.force.z));
        const Vec3 m(lane(moment.x), lane(moment.y), lane(moment.z));
        const Index a = ia[i], b = ib[i];
        force_out[a] += f;
        torque_out[a] -= lane(la) * m;
        force_out[b] -= f;
        torque_out[b] -= lane(lb) * m;
        if constexpr (Rolling::kHasHistory) {
          const Vec3 mr(lane(res.rolling_torque.x), lane(res.rolling_torque.y), lane(res.rolling_torque.z));
          torque_out[a] += mr;
          torque_out[b] -= mr;
        }
      }
    }
    for (int i = 0; i < kLanesOf<T>; ++i) {
      if constexpr (std::is_same_v<T, double>) s.regime[k] = to_case(res.regime);
      else s.regime[k + i] = to_case(res.regime[i]);
    }
  }

  template <class Normal, class Rolling>
  void run(const Normal& law, const Rolling&, std::size_t begin, std::size_t end) const {
    std::size_t k = begin;
    for (; k + simd::kLanes <= end; k += simd::kLanes) lanes<simd::Real, Normal, Rolling>(law, k);
    for (; k < end; ++k) lanes<double, Normal, Rolling>(law, k);
  }
};

struct WallKernel {
  const Simulation* sim;
  const Vec3* x;
  const Vec3* v;
  const Vec3* w;
  const double* r;
  const Wall* walls;
  const PairTable* table;
  double dt;
  ContactSet* c;

  template <class Normal, class Rolling>
  void run(const Normal& law, const Rolling&, std::size_t begin, std::size_t end) const {
    ContactSet& s = *c;
    for (std::size_t k = begin; k < end; ++k) {
      const Index p = s.first[k];
      const Wall& wall = walls[s.second[k]];
      const ContactConstants cc = sim->wall_constants(p, s.second[k]);
      const double overlap = r[p] - wall.normal_sign * (x[p][wall.axis] - wall.position);
      const double law_overlap = overlap > -cc.reach ? overlap : -cc.reach - 1.0;
      V3<double> n = V3<double>::zero();
      (&n.x)[wall.axis] = wall.normal_sign;
      const double la = r[p] - 0.5 * overlap;
      const V3<double> wp{w[p].x(), w[p].y(), w[p].z()};
      V3<double> vc = V3<double>{v[p].x(), v[p].y(), v[p].z()} - (la * wp).cross(n);
      (&vc.x)[wall.axis] -= wall.velocity;
      V3<double> spring = load3<double>(s.tangential, k);
      double spring_stiffness = s.tangential_stiffness[k];
      V3<double> theta = V3<double>::zero();
      if constexpr (Rolling::kHasHistory) theta = load3<double>(s.rolling, k);
      const PairProperties& pp = (*table)[cc.properties];
      const detail::PairParams<double> params{pp.effective_modulus, pp.effective_shear_modulus,
                                              pp.friction, pp.damping_ratio, pp.rolling_friction};
      const detail::Resolved<double> res = detail::resolve<Normal, Rolling, double>(
          law, n, law_overlap, vc, wp, cc.effective_radius, cc.effective_mass, cc.roughness, cc.mu,
          params, dt, spring, spring_stiffness, theta);
      store3<double>(s.tangential, k, spring);
      s.tangential_stiffness[k] = spring_stiffness;
      store3<double>(s.force, k, res.force);
      store3<double>(s.moment, k, n.cross(res.tangential));
      if constexpr (Rolling::kHasHistory) {
        store3<double>(s.rolling, k, theta);
        store3<double>(s.rolling_torque, k, res.rolling_torque);
      }
      s.overlap[k] = overlap;
      s.regime[k] = to_case(res.regime);
    }
  }
};

}  // namespace

void Simulation::compute_forces() {
  if (!initialised_) {
    initialise();
    return;
  }
  evaluate_forces(false);
}

void Simulation::evaluate_forces(bool kick) {
  if (needs_rebuild()) rebuild();
  // One thread: accumulate in the force loop (no gather pass). Several: per-contact slots, then
  // a per-sphere gather. Both add the same terms in the same order (bitwise identical).
  const bool direct = parallel_->arena.max_concurrency() == 1;
  if (direct) {
    std::fill(particles_.force.begin(), particles_.force.end(), Vec3::Zero());
    std::fill(particles_.torque.begin(), particles_.torque.end(), Vec3::Zero());
  }
  Vec3 length = Vec3::Zero(), inv_length = Vec3::Zero(), rate = Vec3::Zero();
  for (int q = 0; q < 3; ++q) {
    if (domain_.periodic[q]) {
      length[q] = domain_.length[q];
      inv_length[q] = 1.0 / domain_.length[q];
      rate[q] = domain_.strain_rate[q];
    }
  }
  const double dt = dt_;
  if (!kick || packed_stale_) pack();
  auto first_double = [](std::vector<Quad>& q) { return q.empty() ? nullptr : q.data()->v; };
  const PairKernel pk{first_double(quad_x_), first_double(quad_v_), first_double(quad_w_), particles_.material.data(),
                      length, inv_length, rate, &pairs_table_, dt, &pairs_,
                      direct ? particles_.force.data() : nullptr,
                      direct ? particles_.torque.data() : nullptr};
  const WallKernel wk{this, particles_.position.data(), particles_.velocity.data(),
                      particles_.angular_velocity.data(), particles_.radius.data(), walls_.data(),
                      &pairs_table_, dt, &wall_pairs_};
  std::visit(
      [&](const auto& normal, const auto& rolling) {
        if (direct) pk.run(normal, rolling, 0, pairs_.size());
        else parallel_->for_range(pairs_.size(), kGrain, [&](std::size_t b, std::size_t e) {
          pk.run(normal, rolling, b, e);
        });
        if (wall_pairs_.size() > 0) {
          parallel_->for_range(wall_pairs_.size(), kGrain, [&](std::size_t b, std::size_t e) {
            wk.run(normal, rolling, b, e);
          });
        }
      },
      model_.normal, model_.rolling);

  // Gather: each particle sums its contacts in contact-index order (thread-count independent).
  const Vec3 g = config_.gravity;
  const double h = 0.5 * dt_, lambda = config_.local_damping;
  const bool rolling = model_.has_rolling();
  parallel_->for_range(particles_.size(), kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      Vec3 f = Vec3::Zero(), t = Vec3::Zero();
      if (direct) {
        f = particles_.force[p];
        t = particles_.torque[p];
      }
      for (Index e = direct ? incident_start_[p + 1] : incident_start_[p]; e < incident_start_[p + 1]; ++e) {
        const Index entry = incident_[e];
        const Index k = entry >> 1;
        // Torque = -(lever arm) moment (+ rolling torque): the lever arm is the distance from
        // the centre to the middle of the overlap, r - delta / 2.
        const double arm = particles_.radius[p] - 0.5 * pairs_.overlap[k];
        if (entry & 1u) {
          f -= pairs_.force[k];
          t -= arm * pairs_.moment[k];
          if (rolling) t -= pairs_.rolling_torque[k];
        } else {
          f += pairs_.force[k];
          t -= arm * pairs_.moment[k];
          if (rolling) t += pairs_.rolling_torque[k];
        }
      }
      for (Index k = wall_start_[p]; k < wall_start_[p + 1]; ++k) {
        const double arm = particles_.radius[p] - 0.5 * wall_pairs_.overlap[k];
        f += wall_pairs_.force[k];
        t -= arm * wall_pairs_.moment[k];
        if (rolling) t += wall_pairs_.rolling_torque[k];
      }
      f += particles_.mass[p] * g;
      particles_.force[p] = f;
      particles_.torque[p] = t;
      if (kick) {  // second half of the velocity-Verlet kick, fused with the gather
        Vec3& v = particles_.velocity[p];
        Vec3& w = particles_.angular_velocity[p];
        if (lambda > 0.0) {
          v += (h / particles_.mass[p]) * local_damping(f, v, lambda);
          w += (h / particles_.inertia[p]) * local_damping(t, w, lambda);
        } else {
          v += (h / particles_.mass[p]) * f;
          w += (h / particles_.inertia[p]) * t;
        }
      }
    }
  });

  wall_force_.assign(walls_.size(), Vec3::Zero());
  for (std::size_t k = 0; k < wall_pairs_.size(); ++k) wall_force_[wall_pairs_.second[k]] -= wall_pairs_.force[k];
}

// ---------------------------------------------------------------------------------------------
// Integration (velocity Verlet) and servos

void Simulation::pack() {
  const std::size_t n = particles_.size();
  quad_x_.resize(n);
  quad_v_.resize(n);
  quad_w_.resize(n);
  parallel_->for_range(n, 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      const Vec3 &x = particles_.position[p], &v = particles_.velocity[p], &w = particles_.angular_velocity[p];
      quad_x_[p] = {{x.x(), x.y(), x.z(), particles_.radius[p]}};
      quad_v_[p] = {{v.x(), v.y(), v.z(), particles_.mass[p]}};
      quad_w_[p] = {{w.x(), w.y(), w.z(), 0.0}};
    }
  });
  packed_stale_ = false;
}

void Simulation::kick_drift() {
  const double dt = dt_, h = 0.5 * dt_;
  const double lambda = config_.local_damping;
  Vec3 scale = Vec3::Ones(), affine = Vec3::Zero(), length = Vec3::Zero(), inv = Vec3::Zero();
  for (int q = 0; q < 3; ++q) {
    if (domain_.periodic[q]) {
      affine[q] = domain_.strain_rate[q] * dt;
      domain_.length[q] *= 1.0 + affine[q];
      scale[q] = domain_.length[q] / length_at_build_[q];
      length[q] = domain_.length[q];
      inv[q] = 1.0 / domain_.length[q];
    }
  }
  const Vec3 lo = domain_.lo;
  const double max_u2 = parallel_->arena.execute([&] {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, particles_.size(), 2048), 0.0,
        [&](const tbb::blocked_range<std::size_t>& r, double acc) {
          for (std::size_t p = r.begin(); p != r.end(); ++p) {
            Vec3& v = particles_.velocity[p];
            Vec3& w = particles_.angular_velocity[p];
            if (lambda > 0.0) {
              v += (h / particles_.mass[p]) * local_damping(particles_.force[p], v, lambda);
              w += (h / particles_.inertia[p]) * local_damping(particles_.torque[p], w, lambda);
            } else {
              v += (h / particles_.mass[p]) * particles_.force[p];
              w += (h / particles_.inertia[p]) * particles_.torque[p];
            }
            Vec3& x = particles_.position[p];
            x += dt * v + affine.cwiseProduct(x - lo);
            Vec3 u = x - lo - scale.cwiseProduct(position_at_build_[p] - lo);
            for (int q = 0; q < 3; ++q) {
              // wrap into [lo, lo + L) and take the minimum image of the displacement
              const double f = std::floor((x[q] - lo[q]) * inv[q]);
              x[q] -= length[q] * f;
              u[q] -= length[q] * std::nearbyint(u[q] * inv[q]);
            }
            acc = std::max(acc, u.squaredNorm());
            quad_x_[p] = {{x.x(), x.y(), x.z(), particles_.radius[p]}};
            quad_v_[p] = {{v.x(), v.y(), v.z(), particles_.mass[p]}};
            quad_w_[p] = {{w.x(), w.y(), w.z(), 0.0}};
          }
          return acc;
        },
        [](double a, double b) { return std::max(a, b); });
  });
  max_displacement2_ = std::max(max_displacement2_, max_u2);
  packed_stale_ = false;
  for (Wall& w : walls_) w.position += w.velocity * dt;
}

// Servo control (docs/PHYSICS.md, "Servo control"). The controller predicts the stress change of
// the next step from the contacts' elastic stiffness k and viscous coefficient gamma: moving at v
// instead of v_prev changes the force by k dt v + gamma (v - v_prev). It picks the v that removes
// the fraction `relaxation` of the stress error, within the speed limit. Without the gamma term
// a servo on viscously damped contacts chatters between +-max_speed.
void Simulation::update_servos() {
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& wall = walls_[w];
    if (wall.control != WallControl::stress) continue;
    double k_sum = 0.0, gamma_sum = 0.0;
    for (std::size_t k = 0; k < wall_pairs_.size(); ++k) {
      if (wall_pairs_.second[k] != w || wall_pairs_.regime[k] == ContactCase::none) continue;
      const ContactConstants c = wall_constants(wall_pairs_.first[k], static_cast<Index>(w));
      const double stiffness = normal_response(c, wall_pairs_.overlap[k]).stiffness;
      k_sum += stiffness;
      gamma_sum += damping_coefficient(c, stiffness);
    }
    const double error = wall.target_stress - wall_stress(w);  // > 0: push inwards
    const double inward_prev = wall.normal_sign * wall.velocity;
    double inward;
    if (k_sum > 0.0)
      inward = (wall.relaxation * error * wall_area(w) + gamma_sum * inward_prev) /
               (k_sum * dt_ + gamma_sum);
    else inward = error > 0.0 ? wall.max_speed : -wall.max_speed;
    inward = std::clamp(inward, -wall.max_speed, wall.max_speed);
    wall.velocity = wall.normal_sign * inward;
  }
  bool any = false;
  for (const CellServo& s : cell_servo_) any = any || s.active;
  if (!any) return;
  const Mat3 sigma = contact_stress(*this);
  const CellResponse response = cell_axis_response(*this);
  for (int q = 0; q < 3; ++q) {
    const CellServo& s = cell_servo_[q];
    if (!s.active || !domain_.periodic[q]) continue;
    const double error = s.target_stress - sigma(q, q);  // > 0: compress (negative rate)
    const double k = response.stiffness[q], c = response.damping[q];
    double rate;
    if (k > 0.0) rate = (c * domain_.strain_rate[q] - s.relaxation * error) / (k * dt_ + c);
    else rate = error > 0.0 ? -s.max_strain_rate : s.max_strain_rate;
    domain_.strain_rate[q] = std::clamp(rate, -s.max_strain_rate, s.max_strain_rate);
  }
}

void Simulation::step() {
  if (!initialised_) initialise();
  kick_drift();
  evaluate_forces(true);
  update_servos();
  time_ += dt_;
  ++steps_;
}

void Simulation::run(std::uint64_t n) {
  for (std::uint64_t i = 0; i < n; ++i) step();
}

// ---------------------------------------------------------------------------------------------
// Sample geometry

SampleBox Simulation::sample_box() const {
  SampleBox box{Vec3::Zero(), Vec3::Zero()};
  for (int q = 0; q < 3; ++q) {
    if (domain_.periodic[q]) {
      box.lo[q] = domain_.lo[q];
      box.length[q] = domain_.length[q];
      continue;
    }
    double lo = std::numeric_limits<double>::quiet_NaN(), hi = lo;
    for (const Wall& w : walls_) {
      if (w.axis != q) continue;
      if (w.normal_sign > 0) lo = std::isnan(lo) ? w.position : std::max(lo, w.position);
      else hi = std::isnan(hi) ? w.position : std::min(hi, w.position);
    }
    if (std::isnan(lo) || std::isnan(hi)) {
      double mn = std::numeric_limits<double>::max(), mx = -mn;
      for (std::size_t p = 0; p < particles_.size(); ++p) {
        mn = std::min(mn, particles_.position[p][q] - particles_.radius[p]);
        mx = std::max(mx, particles_.position[p][q] + particles_.radius[p]);
      }
      if (std::isnan(lo)) lo = mn;
      if (std::isnan(hi)) hi = mx;
    }
    box.lo[q] = lo;
    box.length[q] = hi - lo;
  }
  return box;
}

double Simulation::wall_area(std::size_t w) const {
  const SampleBox box = sample_box();
  const int q = walls_[w].axis;
  return box.length[(q + 1) % 3] * box.length[(q + 2) % 3];
}

double Simulation::wall_stress(std::size_t w) const {
  if (wall_force_.size() != walls_.size()) return 0.0;
  const Wall& wall = walls_[w];
  return -wall.normal_sign * wall_force_[w][wall.axis] / wall_area(w);
}

}  // namespace sdem
