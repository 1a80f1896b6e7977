#include "engine/integrate/velocity_verlet.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sdem {

namespace {

constexpr std::size_t kGrain = 512;

// Cundall's local damping: each component of F reduced by lambda |F_q| against the velocity.
inline Vec3 local_damping(const Vec3& f, const Vec3& v, double lambda) {
  Vec3 out = f;
  for (int q = 0; q < 3; ++q) {
    if (v[q] > 0.0)
      out[q] -= lambda * std::abs(f[q]);
    else if (v[q] < 0.0)
      out[q] += lambda * std::abs(f[q]);
  }
  return out;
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
  const double max_u2 = parallel.max_over(particles.size(), 2048, [&](std::size_t begin, std::size_t end, double acc) {
    for (std::size_t p = begin; p != end; ++p) {
      Vec3& v = particles.velocity[p];
      Vec3& w = particles.angular_velocity[p];
      if (lambda > 0.0) {
        v += packed.kick_v[p] * local_damping(particles.force[p], v, lambda);
        w += packed.kick_w[p] * local_damping(particles.torque[p], w, lambda);
      } else {
        v += packed.kick_v[p] * particles.force[p];
        w += packed.kick_w[p] * particles.torque[p];
      }
      Vec3& x = particles.position[p];
      x += dt * v + affine.cwiseProduct(x - lo);
      Vec3 u = x - lo - scale.cwiseProduct(at_build[p] - lo);
      for (int q = 0; q < 3; ++q) {
        // wrap into [lo, lo + L) and take the minimum image of the displacement
        const double f = std::floor((x[q] - lo[q]) * inv[q]);
        x[q] -= length[q] * f;
        u[q] -= length[q] * std::nearbyint(u[q] * inv[q]);
      }
      acc = std::max(acc, u.squaredNorm());
      packed.x[p] = {{x.x(), x.y(), x.z(), particles.radius[p]}};
      packed.v[p] = {{v.x(), v.y(), v.z(), particles.mass[p]}};
      packed.w[p] = {{w.x(), w.y(), w.z(), 0.0}};
    }
    return acc;
  });
  packed.stale = false;
  for (Wall& w : s.walls) w.position += w.velocity * dt;
  return max_u2;
}

void gather_forces(State& s, const VerletSettings& settings, bool kick, bool accumulated, PackedParticles& packed,
                   Parallel& parallel) {
  // Gather: each particle sums its contacts in contact-index order (thread-count independent).
  Particles& particles = s.particles;
  const ContactSet& pairs = s.pairs;
  const ContactSet& wall_pairs = s.wall_pairs;
  const Incidence& inc = s.incidence;
  const bool direct = accumulated;
  const Vec3 g = settings.gravity;
  const double lambda = settings.local_damping;
  if (kick && (packed.kick_h != 0.5 * s.dt || packed.kick_v.size() != particles.size()))
    throw std::logic_error("gather_forces: kick factors not computed for this time step");
  const bool rolling = s.model.has_rolling();
  parallel.for_range(particles.size(), kGrain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      Vec3 f = Vec3::Zero(), t = Vec3::Zero();
      if (direct) {
        simd::Record& fp = packed.force[p];
        simd::Record& tp = packed.torque[p];
        f = Vec3(fp[0], fp[1], fp[2]);
        t = Vec3(tp[0], tp[1], tp[2]);
        fp = simd::Record{};
        tp = simd::Record{};
      }
      for (Index e = direct ? inc.start[p + 1] : inc.start[p]; e < inc.start[p + 1]; ++e) {
        const Index entry = inc.entries[e];
        const Index k = entry >> 1;
        // Torque = -(lever arm) moment (+ rolling torque): the lever arm is the distance from
        // the centre to the middle of the overlap, r - delta / 2.
        const double arm = particles.radius[p] - 0.5 * pairs.overlap[k];
        if (entry & 1u) {
          f -= pairs.force[k];
          t -= arm * pairs.moment[k];
          if (rolling) t -= pairs.rolling_torque[k];
        } else {
          f += pairs.force[k];
          t -= arm * pairs.moment[k];
          if (rolling) t += pairs.rolling_torque[k];
        }
      }
      for (Index k = inc.wall_start[p]; k < inc.wall_start[p + 1]; ++k) {
        const double arm = particles.radius[p] - 0.5 * wall_pairs.overlap[k];
        f += wall_pairs.force[k];
        t -= arm * wall_pairs.moment[k];
        if (rolling) t += wall_pairs.rolling_torque[k];
      }
      f += particles.mass[p] * g;
      particles.force[p] = f;
      particles.torque[p] = t;
      if (kick) {  // second half of the velocity-Verlet kick, fused with the gather
        Vec3& v = particles.velocity[p];
        Vec3& w = particles.angular_velocity[p];
        if (lambda > 0.0) {
          v += packed.kick_v[p] * local_damping(f, v, lambda);
          w += packed.kick_w[p] * local_damping(t, w, lambda);
        } else {
          v += packed.kick_v[p] * f;
          w += packed.kick_w[p] * t;
        }
      }
    }
  });

  s.wall_force.assign(s.walls.size(), Vec3::Zero());
  for (std::size_t k = 0; k < wall_pairs.size(); ++k) s.wall_force[wall_pairs.second[k]] -= wall_pairs.force[k];
}

}  // namespace sdem
