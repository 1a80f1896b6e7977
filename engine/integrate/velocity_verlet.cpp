#include "engine/integrate/velocity_verlet.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace sdem {

namespace {

// The per-sphere passes' parts start at multiples of 64 spheres (no cache line of the arrays
// written by two threads).
constexpr std::size_t kAlign = 64;

using simd::Record;

// A sphere's vector as a record (x, y, z, 0), and back.
// (Element by element: a 24-byte memcpy into a 32-byte vector goes through the stack, and the
// wide load after narrow stores stalls.)
inline Record record(const Vec3& a) noexcept { return Record{a[0], a[1], a[2], 0.0}; }
inline void store(Vec3& a, const Record& r) noexcept {
  a[0] = r[0];
  a[1] = r[1];
  a[2] = r[2];
}

using simd::round_lanes;
using simd::Rounding;

// Cundall's local damping: each component of F reduced by lambda |F_q| against the velocity.
inline Record local_damping(const Record& f, const Record& v, double lambda) noexcept {
  const Record magnitude =
      reinterpret_cast<Record>(reinterpret_cast<simd::RecordMask>(f) & (simd::RecordMask{} + 0x7fffffffffffffff));
  const Record t = lambda * magnitude;
  return v > 0.0 ? f - t : (v < 0.0 ? f + t : f);
}

// The maximum of body(begin, end) over the parts of the n spheres, cut by the loop's own shares:
// each per-sphere pass is balanced on its own time (a pass balanced only with the pair loop's
// cuts left one thread waiting at each of its ends; docs/notes/performance-journal.md, "Issue 15, seventh part").
template <class F>
double for_spheres(Parallel& parallel, Parallel::Loop loop, std::size_t n, F&& body) {
  std::vector<double>& result = parallel.part_results();
  parallel.for_parts(loop, n, kAlign, [&](int t, std::size_t begin, std::size_t end) { result[t] = body(begin, end); });
  return *std::max_element(result.begin(), result.end());
}

// Half a kick of velocity v and spin w by force f and torque t: the factors h/m and h/I, with
// local damping lambda.
inline void half_kick(Record& v, Record& w, const Record& f, const Record& t, double kick_v, double kick_w,
                      double lambda) noexcept {
  if (lambda > 0.0) {
    v += kick_v * local_damping(f, v, lambda);
    w += kick_w * local_damping(t, w, lambda);
  } else {
    v += kick_v * f;
    w += kick_w * t;
  }
}

void compute_kick_factors(const Particles& particles, double h, PackedParticles& packed, Parallel& parallel) {
  const std::size_t n = particles.size();
  packed.kick_v.resize(n);
  packed.kick_w.resize(n);
  parallel.for_range(n, 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      packed.kick_v[p] = h / particles.mass[p];
      packed.kick_w[p] = h / particles.inertia[p];
    }
  });
  packed.kick_h = h;
}

}  // namespace

void pack(const Particles& particles, double dt, PackedParticles& packed, Parallel& parallel) {
  const std::size_t n = particles.size();
  packed.x.resize(n);
  packed.v.resize(n);
  packed.w.resize(n);
  packed.sums.assign(n, detail::SphereSums{});
  parallel.for_range(n, 4096, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      const Vec3 &x = particles.position[p], &v = particles.velocity[p], &w = particles.angular_velocity[p];
      packed.x[p] = {{x.x(), x.y(), x.z(), particles.radius[p]}};
      packed.v[p] = {{v.x(), v.y(), v.z(), particles.mass[p]}};
      packed.w[p] = {{w.x(), w.y(), w.z(), 0.0}};
    }
  });
  compute_kick_factors(particles, 0.5 * dt, packed, parallel);
  packed.stale = false;
}

double kick_drift(State& s, const VerletSettings& settings, const std::vector<Vec3>& at_build,
                  const Vec3& length_at_build, PackedParticles& packed, Parallel& parallel) {
  Particles& particles = s.particles;
  Domain& domain = s.domain;
  const double dt = s.dt, h = 0.5 * s.dt;
  const double lambda = settings.local_damping;
  Vec3 scale = Vec3::Ones(), affine = Vec3::Zero(), length = Vec3::Zero(), inv = Vec3::Zero();
  for (int q = 0; q < 3; ++q) {
    if (domain.periodic[q]) {
      affine[q] = domain.strain_rate[q] * dt;
      domain.length[q] *= 1.0 + affine[q];
      scale[q] = domain.length[q] / length_at_build[q];
      length[q] = domain.length[q];
      inv[q] = 1.0 / domain.length[q];
    }
  }
  const Vec3 lo = domain.lo;
  if (packed.kick_h != h || packed.kick_v.size() != particles.size())
    compute_kick_factors(particles, h, packed, parallel);
  // Four lanes per sphere (x, y, z, 0): every component gets the same IEEE operations as the
  // scalar form (x += dt v + affine (x - lo), then wrap and the displacement's minimum image), so
  // the same bits, in one vector operation instead of three.
  using R = simd::Record;
  const R lo4 = record(lo), affine4 = record(affine), scale4 = record(scale), length4 = record(length),
          inv4 = record(inv);
  const double max_u2 =
      for_spheres(parallel, Parallel::Loop::kick, particles.size(), [&](std::size_t begin, std::size_t end) {
        // Everything the loop reads once in locals: through the captured references the
        // compiler reloaded each of them for every sphere (a store to a sphere's vector might
        // have changed them), and the loop's cost is its instruction count.
        const R lo = lo4, aff = affine4, sc = scale4, len = length4, il = inv4;
        const double step = dt, damping = lambda;
        double acc = 0.0;
        Vec3* const vel = particles.velocity.data();
        Vec3* const spin = particles.angular_velocity.data();
        Vec3* const pos = particles.position.data();
        const Vec3* const force = particles.force.data();
        const Vec3* const torque = particles.torque.data();
        const Vec3* const built = at_build.data();
        const double* const kick_v = packed.kick_v.data();
        const double* const kick_w = packed.kick_w.data();
        const double* const radius = particles.radius.data();
        const double* const mass = particles.mass.data();
        detail::Quad* const qx = packed.x.data();
        detail::Quad* const qv = packed.v.data();
        detail::Quad* const qw = packed.w.data();
        for (std::size_t p = begin; p != end; ++p) {
          R v = record(vel[p]), w = record(spin[p]);
          const R f = record(force[p]), t = record(torque[p]);
          half_kick(v, w, f, t, kick_v[p], kick_w[p], damping);
          R x = record(pos[p]);
          x += step * v + aff * (x - lo);
          R u = x - lo - sc * (record(built[p]) - lo);
          // wrap into [lo, lo + L) and take the minimum image of the displacement
          x -= len * round_lanes<Rounding::down>((x - lo) * il);
          u -= len * round_lanes<Rounding::nearest>(u * il);
          acc = std::max(acc, u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
          store(vel[p], v);
          store(spin[p], w);
          store(pos[p], x);
          R rx = x, rv = v;
          rx[3] = radius[p];
          rv[3] = mass[p];
          std::memcpy(qx[p].v, &rx, sizeof rx);
          std::memcpy(qv[p].v, &rv, sizeof rv);
          std::memcpy(qw[p].v, &w, sizeof w);
        }
        return acc;
      });
  packed.stale = false;
  for (Wall& w : s.walls) w.position += w.velocity * dt;
  return max_u2;
}

void plan_shared(const State& s, std::vector<std::size_t> cut, std::uint64_t rebuilds, SharedSpheres& shared) {
  const std::size_t n = s.pairs.size();
  if (cut.size() < 2 || cut.front() != 0 || cut.back() != n || !std::is_sorted(cut.begin(), cut.end()))
    throw std::logic_error("plan_shared: the cuts must rise from 0 to the number of pairs");
  shared.cut = std::move(cut);
  auto range_of = [&](std::size_t k) {  // r with cut[r] <= k < cut[r + 1]
    return std::upper_bound(shared.cut.begin() + 1, shared.cut.end() - 1, k) - shared.cut.begin() - 1;
  };
  const Incidence& inc = s.incidence;
  const std::size_t spheres = s.particles.size();
  shared.is_shared.assign(spheres, 0);
  // A sphere's contacts in its first range are added directly by that range's thread: in
  // contact order they come first, so they make the same partial sum as on one thread. Only its
  // contacts in later ranges leave records, added to that sum in contact order by the gather.
  std::vector<std::ptrdiff_t> first_range(spheres, 0);
  for (std::size_t p = 0; p < spheres; ++p) {
    if (inc.start[p] == inc.start[p + 1]) continue;
    first_range[p] = range_of(inc.entries[inc.start[p]] >> 1);
    shared.is_shared[p] = first_range[p] != range_of(inc.entries[inc.start[p + 1] - 1] >> 1);
  }
  shared.side.resize(n);
  shared.slot_of.assign(n, 0);
  Index slots = 0;
  std::ptrdiff_t r = 0;  // the range of contact k
  for (std::size_t k = 0; k < n; ++k) {
    while (k >= shared.cut[r + 1]) ++r;
    const Index a = s.pairs.first[k], b = s.pairs.second[k];
    const bool later_a = shared.is_shared[a] && r != first_range[a],
               later_b = shared.is_shared[b] && r != first_range[b];
    shared.side[k] = static_cast<std::uint8_t>((later_a ? 1u : 0u) | (later_b ? 2u : 0u));
    if (shared.side[k] != 0) shared.slot_of[k] = slots++;
  }
  shared.records.resize(slots);
  shared.rebuild = rebuilds;
  shared.contacts = n;
}

void plan_shared(const State& s, int ranges, std::uint64_t rebuilds, SharedSpheres& shared) {
  const std::size_t n = s.pairs.size(), lanes = static_cast<std::size_t>(simd::kLanes);
  std::vector<std::size_t> cut(static_cast<std::size_t>(ranges) + 1, n);
  for (int r = 0; r < ranges; ++r)
    cut[r] = std::min(n, n * static_cast<std::size_t>(r) / static_cast<std::size_t>(ranges) / lanes * lanes);
  plan_shared(s, std::move(cut), rebuilds, shared);
}

void gather_forces(State& s, const VerletSettings& settings, bool kick, const SharedSpheres* shared,
                   PackedParticles& packed, Parallel& parallel) {
  Particles& particles = s.particles;
  const ContactSet& wall_pairs = s.wall_pairs;
  const Incidence& inc = s.incidence;
  const Vec3 g = settings.gravity;
  const double lambda = settings.local_damping;
  if (kick && (packed.kick_h != 0.5 * s.dt || packed.kick_v.size() != particles.size()))
    throw std::logic_error("gather_forces: kick factors not computed for this time step");
  const bool rolling = s.model.has_rolling();
  // Records (x, y, z, 0), as in kick_drift: the same operations per component, one vector each.
  auto column = [](const Vec3Column& c, std::size_t k) { return Record{c.x[k], c.y[k], c.z[k], 0.0}; };
  const Record g4 = record(g);
  const std::uint8_t* is_shared = shared != nullptr ? shared->is_shared.data() : nullptr;
  for_spheres(parallel, Parallel::Loop::gather, particles.size(), [&](std::size_t begin, std::size_t end) {
    // Locals instead of the captured references, as in kick_drift.
    detail::SphereSums* const sums = packed.sums.data();
    const Index* const wall_start = inc.wall_start.data();
    const double* const radius = particles.radius.data();
    const double* const mass = particles.mass.data();
    const double* const kick_v = packed.kick_v.data();
    const double* const kick_w = packed.kick_w.data();
    Vec3* const force = particles.force.data();
    Vec3* const torque = particles.torque.data();
    Vec3* const vel = particles.velocity.data();
    Vec3* const spin = particles.angular_velocity.data();
    const Record gravity = g4;
    const double damping = lambda;
    const bool with_kick = kick;
    for (std::size_t p = begin; p < end; ++p) {
      Record f = sums[p].force, t = sums[p].torque;
      if (is_shared != nullptr && is_shared[p] != 0) {
        // A shared sphere: the partial sum of its first range's contacts, then the later
        // ranges' terms from their records, in contact order: the same sum as on one thread.
        for (Index e = inc.start[p]; e < inc.start[p + 1]; ++e) {
          const Index entry = inc.entries[e];
          if (((shared->side[entry >> 1] >> (entry & 1u)) & 1u) == 0) continue;  // added directly
          const detail::ContactRecord& r = shared->records[shared->slot_of[entry >> 1]];
          if (entry & 1u) {
            f -= r.force;
            t -= r.moment_second;
            if (rolling) t -= r.rolling;
          } else {
            f += r.force;
            t -= r.moment_first;
            if (rolling) t += r.rolling;
          }
        }
      }
      sums[p] = detail::SphereSums{};
      for (Index k = wall_start[p]; k < wall_start[p + 1]; ++k) {
        const double arm = radius[p] - 0.5 * wall_pairs.overlap[k];
        f += column(wall_pairs.force, k);
        t -= arm * column(wall_pairs.moment, k);
        if (rolling) t += column(wall_pairs.rolling_torque, k);
      }
      f += mass[p] * gravity;
      store(force[p], f);
      store(torque[p], t);
      if (with_kick) {  // second half of the velocity-Verlet kick, fused with the gather
        Record v = record(vel[p]), w = record(spin[p]);
        half_kick(v, w, f, t, kick_v[p], kick_w[p], damping);
        store(vel[p], v);
        store(spin[p], w);
      }
    }
    return 0.0;
  });

  s.wall_force.assign(s.walls.size(), Vec3::Zero());
  for (std::size_t k = 0; k < wall_pairs.size(); ++k) s.wall_force[wall_pairs.second[k]] -= wall_pairs.force[k];
}

}  // namespace sdem
