#include "engine/integrate/velocity_verlet.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace sdem {

namespace {

constexpr std::size_t kGrain = 512;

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

// floor or nearbyint (the current rounding mode), lane by lane: exact operations, the same
// results as std::floor and std::nearbyint.
enum class Rounding { down, nearest };
template <Rounding kMode>
inline Record round_lanes(Record a) noexcept {
#if defined(__AVX__)
  constexpr int mode = (kMode == Rounding::down ? _MM_FROUND_TO_NEG_INF : _MM_FROUND_CUR_DIRECTION) | _MM_FROUND_NO_EXC;
  return reinterpret_cast<Record>(_mm256_round_pd(reinterpret_cast<__m256d>(a), mode));
#else
  for (int i = 0; i < 4; ++i) a[i] = kMode == Rounding::down ? std::floor(a[i]) : std::nearbyint(a[i]);
  return a;
#endif
}

// Cundall's local damping: each component of F reduced by lambda |F_q| against the velocity.
inline Record local_damping(const Record& f, const Record& v, double lambda) noexcept {
  const Record magnitude =
      reinterpret_cast<Record>(reinterpret_cast<simd::RecordMask>(f) & (simd::RecordMask{} + 0x7fffffffffffffff));
  const Record t = lambda * magnitude;
  return v > 0.0 ? f - t : (v < 0.0 ? f + t : f);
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
  packed.force.assign(n, simd::Record{});
  packed.torque.assign(n, simd::Record{});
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
  const double max_u2 = parallel.max_over(particles.size(), 2048, [&](std::size_t begin, std::size_t end, double acc) {
    Vec3* const vel = particles.velocity.data();
    Vec3* const spin = particles.angular_velocity.data();
    Vec3* const pos = particles.position.data();
    const Vec3* const force = particles.force.data();
    const Vec3* const torque = particles.torque.data();
    const Vec3* const built = at_build.data();
    for (std::size_t p = begin; p != end; ++p) {
      R v = record(vel[p]), w = record(spin[p]);
      const R f = record(force[p]), t = record(torque[p]);
      if (lambda > 0.0) {
        v += packed.kick_v[p] * local_damping(f, v, lambda);
        w += packed.kick_w[p] * local_damping(t, w, lambda);
      } else {
        v += packed.kick_v[p] * f;
        w += packed.kick_w[p] * t;
      }
      R x = record(pos[p]);
      x += dt * v + affine4 * (x - lo4);
      R u = x - lo4 - scale4 * (record(built[p]) - lo4);
      // wrap into [lo, lo + L) and take the minimum image of the displacement
      x -= length4 * round_lanes<Rounding::down>((x - lo4) * inv4);
      u -= length4 * round_lanes<Rounding::nearest>(u * inv4);
      acc = std::max(acc, u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
      store(vel[p], v);
      store(spin[p], w);
      store(pos[p], x);
      R qx = x, qv = v;
      qx[3] = particles.radius[p];
      qv[3] = particles.mass[p];
      std::memcpy(packed.x[p].v, &qx, sizeof qx);
      std::memcpy(packed.v[p].v, &qv, sizeof qv);
      std::memcpy(packed.w[p].v, &w, sizeof w);
    }
    return acc;
  });
  packed.stale = false;
  for (Wall& w : s.walls) w.position += w.velocity * dt;
  return max_u2;
}

void plan_shared(const State& s, int ranges, std::uint64_t rebuilds, SharedSpheres& shared) {
  const std::size_t n = s.pairs.size();
  const std::size_t lanes = static_cast<std::size_t>(simd::kLanes);
  shared.cut.assign(static_cast<std::size_t>(ranges) + 1, n);
  for (int r = 0; r < ranges; ++r)
    shared.cut[r] = std::min(n, n * static_cast<std::size_t>(r) / static_cast<std::size_t>(ranges) / lanes * lanes);
  auto range_of = [&](std::size_t k) {
    return std::upper_bound(shared.cut.begin() + 1, shared.cut.end() - 1, k) - shared.cut.begin();
  };
  const Incidence& inc = s.incidence;
  const std::size_t spheres = s.particles.size();
  std::vector<std::uint8_t> is_shared(spheres, 0);
  shared.spheres.clear();
  for (std::size_t p = 0; p < spheres; ++p) {
    if (inc.start[p] == inc.start[p + 1]) continue;
    const std::size_t k_first = inc.entries[inc.start[p]] >> 1, k_last = inc.entries[inc.start[p + 1] - 1] >> 1;
    if (range_of(k_first) != range_of(k_last)) {
      is_shared[p] = 1;
      shared.spheres.push_back(static_cast<Index>(p));
    }
  }
  shared.side.resize(n);
  shared.slot_of.assign(n, 0);
  Index slots = 0;
  for (std::size_t k = 0; k < n; ++k) {
    shared.side[k] = static_cast<std::uint8_t>(is_shared[s.pairs.first[k]] | (is_shared[s.pairs.second[k]] << 1));
    if (shared.side[k] != 0) shared.slot_of[k] = slots++;
  }
  shared.records.resize(slots);
  shared.rebuild = rebuilds;
  shared.contacts = n;
  shared.ranges = ranges;
}

void sum_shared(const State& s, const SharedSpheres& shared, PackedParticles& packed, Parallel& parallel) {
  const Incidence& inc = s.incidence;
  const bool rolling = s.model.has_rolling();
  parallel.for_range(shared.spheres.size(), 256, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Index p = shared.spheres[i];
      Record f{}, t{};  // as the accumulators start, then the same terms in the same order
      for (Index e = inc.start[p]; e < inc.start[p + 1]; ++e) {
        const Index entry = inc.entries[e];
        const detail::ContactRecord& r = shared.records[shared.slot_of[entry >> 1]];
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
      packed.force[p] = f;
      packed.torque[p] = t;
    }
  });
}

void gather_forces(State& s, const VerletSettings& settings, bool kick, PackedParticles& packed, Parallel& parallel) {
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
  parallel.for_range(particles.size(), kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      Record f = packed.force[p], t = packed.torque[p];
      packed.force[p] = Record{};
      packed.torque[p] = Record{};
      for (Index k = inc.wall_start[p]; k < inc.wall_start[p + 1]; ++k) {
        const double arm = particles.radius[p] - 0.5 * wall_pairs.overlap[k];
        f += column(wall_pairs.force, k);
        t -= arm * column(wall_pairs.moment, k);
        if (rolling) t += column(wall_pairs.rolling_torque, k);
      }
      f += particles.mass[p] * g4;
      store(particles.force[p], f);
      store(particles.torque[p], t);
      if (kick) {  // second half of the velocity-Verlet kick, fused with the gather
        Record v = record(particles.velocity[p]), w = record(particles.angular_velocity[p]);
        if (lambda > 0.0) {
          v += packed.kick_v[p] * local_damping(f, v, lambda);
          w += packed.kick_w[p] * local_damping(t, w, lambda);
        } else {
          v += packed.kick_v[p] * f;
          w += packed.kick_w[p] * t;
        }
        store(particles.velocity[p], v);
        store(particles.angular_velocity[p], w);
      }
    }
  });

  s.wall_force.assign(s.walls.size(), Vec3::Zero());
  for (std::size_t k = 0; k < wall_pairs.size(); ++k) s.wall_force[wall_pairs.second[k]] -= wall_pairs.force[k];
}

}  // namespace sdem
