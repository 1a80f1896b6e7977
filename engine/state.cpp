#include "engine/state.hpp"

#include "engine/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace sdem {

void validate(const State& s) {
  if (s.materials.empty()) throw InputError("materials: at least one material is required");
  for (std::size_t m = 0; m < s.materials.size(); ++m) {
    check_parameters(s.materials[m], "materials/" + std::to_string(m));
  }
  const std::size_t n = s.particles.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::string where = "particle " + std::to_string(s.particles.id[i]);
    if (!(s.particles.radius[i] > 0.0) || !std::isfinite(s.particles.radius[i]))
      throw InputError(where + ": radius must be > 0 m (got " + to_text(s.particles.radius[i]) + ")");
    if (!(s.particles.mass[i] > 0.0) || !std::isfinite(s.particles.mass[i]))
      throw InputError(where + ": mass must be > 0 kg (got " + to_text(s.particles.mass[i]) +
                       "); check the material density");
    if (!(s.particles.roughness[i] >= 0.0))
      throw InputError(where + ": roughness must be >= 0 m (got " + to_text(s.particles.roughness[i]) + ")");
    if (s.particles.material[i] >= s.materials.size())
      throw InputError(where + ": material index " + std::to_string(s.particles.material[i]) + " is undefined (" +
                       std::to_string(s.materials.size()) + " materials)");
    if (!s.particles.position[i].allFinite()) throw InputError(where + ": position is not finite");
  }
  for (int k = 0; k < 3; ++k) {
    if (s.domain.periodic[k] && !(s.domain.length[k] > 0.0))
      throw InputError(std::string("domain/length/") + "xyz"[k] + ": must be > 0 m on a periodic axis");
  }
  for (std::size_t w = 0; w < s.walls.size(); ++w) {
    const Wall& wall = s.walls[w];
    const std::string where = "walls/" + std::to_string(w);
    if (wall.axis < 0 || wall.axis > 2) throw InputError(where + "/axis: must be 0, 1 or 2");
    if (wall.normal_sign != 1 && wall.normal_sign != -1) throw InputError(where + "/normal_sign: must be +1 or -1");
    if (s.domain.periodic[wall.axis]) throw InputError(where + "/axis: a wall cannot lie across a periodic axis");
    if (wall.material >= s.materials.size()) throw InputError(where + "/material: undefined material");
    if (!(wall.roughness >= 0.0)) throw InputError(where + "/roughness: must be >= 0 m");
    if (!(wall.max_speed > 0.0)) throw InputError(where + "/max_speed: must be > 0 m/s");
  }
}

ContactConstants pair_constants(const State& s, Index a, Index b) {
  const Particles& p = s.particles;
  ContactConstants c{};
  c.effective_radius = effective_radius(p.radius[a], p.radius[b]);
  c.effective_mass = effective_mass(p.mass[a], p.mass[b]);
  c.roughness = combined_roughness(p.roughness[a], p.roughness[b]);
  c.properties = p.material[a] * s.material_pairs.count() + p.material[b];
  c.reach = s.model.reach(c.roughness);
  return c;
}

ContactConstants wall_constants(const State& s, Index p, Index w) {
  const Particles& q = s.particles;
  ContactConstants c{};
  c.effective_radius = q.radius[p];  // the wall: infinite radius and mass
  c.effective_mass = q.mass[p];
  c.roughness = combined_roughness(q.roughness[p], s.walls[w].roughness);
  c.properties = q.material[p] * s.material_pairs.count() + s.walls[w].material;
  c.reach = s.model.reach(c.roughness);
  return c;
}

NormalResult normal_response(const State& s, const ContactConstants& c, double overlap) {
  const PairGeometry g{c.roughness, c.effective_radius, s.material_pairs[c.properties].effective_modulus};
  return std::visit([&](const auto& law) { return law.evaluate(kinematics(law, g, overlap)); }, s.model.normal);
}

double damping_coefficient(const State& s, const ContactConstants& c, double stiffness) {
  return s.material_pairs[c.properties].damping_ratio * std::sqrt(c.effective_mass * stiffness);
}

Vec3 pair_normal(const State& s, std::size_t k) {
  const Vec3 d =
      s.domain.minimum_image(s.particles.position[s.pairs.first[k]] - s.particles.position[s.pairs.second[k]]);
  return d.normalized();
}

Vec3 wall_normal(const State& s, std::size_t k) {
  const Wall& w = s.walls[s.wall_pairs.second[k]];
  Vec3 n = Vec3::Zero();
  n[w.axis] = w.normal_sign;
  return n;
}

namespace {

template <class Archive, class Set>
void contact_set_fields(Archive& a, Set& c) {
  a.vector(c.first);
  a.vector(c.second);
  for (auto* v : {&c.tangential, &c.rolling, &c.force, &c.moment, &c.rolling_torque}) {
    a.vector(v->x);
    a.vector(v->y);
    a.vector(v->z);
  }
  a.vector(c.tangential_stiffness);
  a.vector(c.overlap);
  a.vector(c.stiffness);
  a.vector(c.damping);
  a.vector(c.regime);
  a.vector(c.effective_radius);
  a.vector(c.effective_mass);
  a.vector(c.roughness);
  for (auto& t : c.terms) a.vector(t);
  a.value(c.all_rough);
}

void materials(ArchiveWriter& a, const std::vector<Material>& m) {
  a.value<std::uint64_t>(m.size());
  for (const Material& x : m) {
    a.text(x.name);
    for (double v : {x.density, x.youngs_modulus, x.poisson_ratio, x.friction, x.restitution, x.rolling_friction})
      a.value(v);
  }
}

void materials(ArchiveReader& a, std::vector<Material>& m) {
  m.resize(a.get<std::uint64_t>());
  for (Material& x : m) {
    a.text(x.name);
    for (double* v :
         {&x.density, &x.youngs_modulus, &x.poisson_ratio, &x.friction, &x.restitution, &x.rolling_friction})
      a.value(*v);
  }
}

template <class Archive, class S>
void state_fields(Archive& a, S& s) {
  auto& p = s.particles;
  for (auto* v : {&p.position, &p.velocity, &p.angular_velocity, &p.force, &p.torque}) a.vector(*v);
  for (auto* v : {&p.radius, &p.mass, &p.inertia, &p.roughness}) a.vector(*v);
  a.vector(p.material);
  a.vector(p.id);
  a.value(s.domain);
  a.vector(s.walls);
  a.value(s.cell_servo);
  materials(a, s.materials);
  contact_set_fields(a, s.pairs);
  contact_set_fields(a, s.wall_pairs);
  a.vector(s.incidence.start);
  a.vector(s.incidence.entries);
  a.vector(s.incidence.wall_start);
  a.vector(s.wall_force);
  a.value(s.time);
  a.value(s.dt);
  a.value(s.steps);
}

}  // namespace

void save(ArchiveWriter& a, const State& s) { state_fields(a, const_cast<State&>(s)); }

void load(ArchiveReader& a, State& s) {
  state_fields(a, s);
  s.material_pairs = PairTable(s.materials);
}

TimeStepEstimate time_step_estimate(const State& s) {
  TimeStepEstimate e{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  const Particles& q = s.particles;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const Material& m = s.materials[q.material[i]];
    const double g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
    const double t = kPi * q.radius[i] * std::sqrt(m.density / g) / (0.1631 * m.poisson_ratio + 0.8766);
    e.rayleigh = std::min(e.rayleigh, t);
  }
  // The contact bound (docs/PHYSICS.md, "Integration"). In mass-scaled coordinates the stiffness
  // matrix is a sum of one small matrix per contact, A_c; for any vector, x'A x <= sum_c lambda_c
  // (|x_a|^2 + |x_b|^2), so omega_max^2 <= max_i sum_{c at i} lambda_c, with lambda_c the largest
  // eigenvalue of A_c. The normal spring moves the centres: k_n (1/m_a + 1/m_b); the tangential
  // spring also turns both spheres at lever arm r: k_t (1/m_a + 1/m_b + r_a^2/I_a + r_b^2/I_b)
  // (the two act on orthogonal components, so the larger counts); the rolling spring turns them
  // only: k_r (1/I_a + 1/I_b), added (it shares the rotations with the tangential spring).
  std::vector<double> load(q.size(), 0.0);  // sum of lambda_c over the contacts of each sphere [1/s^2]
  double zeta = 0.0;                        // largest damping ratio of a contact [-]
  auto add = [&](const ContactSet& set, std::size_t k, Index a, Index b, const ContactConstants& c, bool wall) {
    const double kn = std::max(normal_response(s, c, set.overlap[k]).stiffness, 0.0);
    const double kt = set.tangential_stiffness.empty() ? 0.0 : std::max(set.tangential_stiffness[k], 0.0);
    const PairProperties& pp = s.material_pairs[c.properties];
    const double inv_m = 1.0 / q.mass[a] + (wall ? 0.0 : 1.0 / q.mass[b]);
    const double inv_i = 1.0 / q.inertia[a] + (wall ? 0.0 : 1.0 / q.inertia[b]);
    const double lever =
        q.radius[a] * q.radius[a] / q.inertia[a] + (wall ? 0.0 : q.radius[b] * q.radius[b] / q.inertia[b]);
    double lambda = std::max(kn * inv_m, kt * (inv_m + lever));
    if (s.model.has_rolling()) {
      const double r = c.effective_radius;
      lambda += 2.25 * kn * pp.rolling_friction * pp.rolling_friction * r * r * inv_i;
    }
    load[a] += lambda;
    if (!wall) load[b] += lambda;
    zeta = std::max(zeta, 0.5 * pp.damping_ratio);
  };
  for (std::size_t k = 0; k < s.pairs.size(); ++k)
    if (s.pairs.regime[k] != ContactCase::none)
      add(s.pairs, k, s.pairs.first[k], s.pairs.second[k], pair_constants(s, s.pairs.first[k], s.pairs.second[k]),
          false);
  for (std::size_t k = 0; k < s.wall_pairs.size(); ++k)
    if (s.wall_pairs.regime[k] != ContactCase::none)
      add(s.wall_pairs, k, s.wall_pairs.first[k], 0, wall_constants(s, s.wall_pairs.first[k], s.wall_pairs.second[k]),
          true);
  const double omega2 = load.empty() ? 0.0 : *std::max_element(load.begin(), load.end());
  // Velocity Verlet with viscous damping of ratio zeta is stable for omega dt <= 2 (sqrt(1 + zeta^2) - zeta).
  if (omega2 > 0.0) e.contact = 2.0 / std::sqrt(omega2) * (std::sqrt(1.0 + zeta * zeta) - zeta);
  return e;
}

SampleBox sample_box(const State& s) {
  SampleBox box{Vec3::Zero(), Vec3::Zero()};
  for (int q = 0; q < 3; ++q) {
    if (s.domain.periodic[q]) {
      box.lo[q] = s.domain.lo[q];
      box.length[q] = s.domain.length[q];
      continue;
    }
    double lo = std::numeric_limits<double>::quiet_NaN(), hi = lo;
    for (const Wall& w : s.walls) {
      if (w.axis != q) continue;
      if (w.normal_sign > 0)
        lo = std::isnan(lo) ? w.position : std::max(lo, w.position);
      else
        hi = std::isnan(hi) ? w.position : std::min(hi, w.position);
    }
    if (std::isnan(lo) || std::isnan(hi)) {
      double mn = std::numeric_limits<double>::max(), mx = -mn;
      for (std::size_t p = 0; p < s.particles.size(); ++p) {
        mn = std::min(mn, s.particles.position[p][q] - s.particles.radius[p]);
        mx = std::max(mx, s.particles.position[p][q] + s.particles.radius[p]);
      }
      if (std::isnan(lo)) lo = mn;
      if (std::isnan(hi)) hi = mx;
    }
    box.lo[q] = lo;
    box.length[q] = hi - lo;
  }
  return box;
}

double wall_area(const State& s, std::size_t w) {
  const SampleBox box = sample_box(s);
  const int q = s.walls[w].axis;
  return box.length[(q + 1) % 3] * box.length[(q + 2) % 3];
}

double wall_stress(const State& s, std::size_t w) {
  if (s.wall_force.size() != s.walls.size()) return 0.0;
  const Wall& wall = s.walls[w];
  return -wall.normal_sign * s.wall_force[w][wall.axis] / wall_area(s, w);
}

}  // namespace sdem
