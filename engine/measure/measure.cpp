#include "engine/measure/measure.hpp"

#include "engine/core/simd.hpp"
#include "engine/state.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace sdem {

namespace {

// The Love-Weber stress (without the volume) and, with `response`, the cell's axis response in
// the same pass over the contacts: one branch vector per contact, each sum in contact order.
// The cell servo calls it every step. The three components of a contact go through one vector of
// four lanes (x, y, z, 0) and the sums stay in registers: per component the same operations in the
// same order as the scalar form (Domain::minimum_image's division and rounding, f_i l_j, then
// (l_q l_q)(l_q l_q) / |l|^2), so the same bits, at a fraction of its time (docs/notes/performance-journal.md,
// "Issue 15, eighth part").
Mat3 stress_pass(const State& st, CellResponse* response) {
  using simd::Record;
  const Particles& p = st.particles;
  const ContactSet& c = st.pairs;
  // Domain::minimum_image in four lanes: d - L nearbyint(d / L) on the periodic axes, d on the others.
  Record length{}, divisor{1.0, 1.0, 1.0, 1.0};
  simd::RecordMask periodic{};
  for (int q = 0; q < 3; ++q) {
    if (!st.domain.periodic[q]) continue;
    length[q] = divisor[q] = st.domain.length[q];
    periodic[q] = -1;
  }
  Record row[3] = {};  // row i: s(i, 0..2)
  Record stiffness_sum{}, damping_sum{};
  if (response != nullptr) {
    for (int q = 0; q < 3; ++q) stiffness_sum[q] = response->stiffness[q], damping_sum[q] = response->damping[q];
  }
  const Vec3* x = p.position.data();
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.regime[k] == ContactCase::none) continue;
    const Vec3 &a = x[c.first[k]], &b = x[c.second[k]];
    const Record d{a[0] - b[0], a[1] - b[1], a[2] - b[2], 0.0};
    const Record l = periodic ? d - length * simd::round_lanes<simd::Rounding::nearest>(d / divisor) : d;
    row[0] += c.force.x[k] * l;
    row[1] += c.force.y[k] * l;
    row[2] += c.force.z[k] * l;
    if (response == nullptr) continue;
    // k and gamma as the last force evaluation computed them (the law's, not recomputed here).
    const double stiffness = c.stiffness[k];
    const double len2 = Vec3(l[0], l[1], l[2]).squaredNorm();
    if (stiffness <= 0.0 || len2 == 0.0) continue;
    const Record l2 = l * l;
    const Record w = l2 * l2 / len2;  // (n_q l_q)^2
    stiffness_sum += stiffness * w;
    damping_sum += c.damping[k] * w;
  }
  Mat3 s;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s(i, j) = row[i][j];
  if (response != nullptr) {
    for (int q = 0; q < 3; ++q) response->stiffness[q] = stiffness_sum[q], response->damping[q] = damping_sum[q];
  }
  const ContactSet& w = st.wall_pairs;
  for (std::size_t k = 0; k < w.size(); ++k) {
    if (w.regime[k] == ContactCase::none) continue;
    const Wall& wall = st.walls[w.second[k]];
    Vec3 arm = Vec3::Zero();  // x_p - x_c: from the contact point to the centre
    arm[wall.axis] = wall.normal_sign * (p.radius[w.first[k]] - 0.5 * w.overlap[k]);
    s += w.force[k] * arm.transpose();
  }
  return s;
}

}  // namespace

Mat3 contact_stress(const State& st) { return stress_pass(st, nullptr) / sample_box(st).volume(); }

double max_relative_overlap(const State& st) {
  const std::vector<double>& r = st.particles.radius;
  const ContactSet& c = st.pairs;
  double worst = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const double d = c.overlap[k];
    if (d > 0.0) worst = std::max(worst, d / std::min(r[c.first[k]], r[c.second[k]]));
  }
  const ContactSet& w = st.wall_pairs;
  for (std::size_t k = 0; k < w.size(); ++k)
    if (w.overlap[k] > 0.0) worst = std::max(worst, w.overlap[k] / r[w.first[k]]);
  return worst;
}

Mat3 boundary_stress(const State& st) {
  Mat3 s = Mat3::Zero();
  int count[3] = {0, 0, 0};
  for (std::size_t w = 0; w < st.walls.size(); ++w) {
    const int q = st.walls[w].axis;
    s(q, q) += wall_stress(st, w);
    ++count[q];
  }
  for (int q = 0; q < 3; ++q) {
    if (count[q] > 0) s(q, q) /= count[q];
  }
  return s;
}

CellLoad cell_load(const State& st) {
  if (st.pairs.stiffness.size() != st.pairs.size())
    throw std::logic_error("cell_load: the contacts' response is kept only while a servo runs");
  CellLoad out{Mat3::Zero(), {Vec3::Zero(), Vec3::Zero()}};
  const Mat3 s = stress_pass(st, &out.response);
  const double v = sample_box(st).volume();
  out.stress = s / v;
  out.response.stiffness /= v;
  out.response.damping /= v;
  return out;
}

CellResponse cell_axis_response(const State& st) { return cell_load(st).response; }

namespace {

// Volume of the lens shared by spheres of radii r1, r2 whose centres are d apart (d < r1 + r2).
double lens_volume(double r1, double r2, double d) {
  if (d >= r1 + r2) return 0.0;
  const double rmin = std::min(r1, r2);
  if (d <= std::abs(r1 - r2)) return 4.0 / 3.0 * kPi * rmin * rmin * rmin;
  const double h = r1 + r2 - d;
  return kPi * h * h * (d * d + 2.0 * d * (r1 + r2) - 3.0 * (r1 - r2) * (r1 - r2)) / (12.0 * d);
}

}  // namespace

double solid_volume(const State& st) {
  const Particles& p = st.particles;
  double v = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) v += 4.0 / 3.0 * kPi * std::pow(p.radius[i], 3);
  const ContactSet& c = st.pairs;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const Index a = c.first[k], b = c.second[k];
    const double d = st.domain.minimum_image(p.position[a] - p.position[b]).norm();
    v -= lens_volume(p.radius[a], p.radius[b], d);
  }
  const ContactSet& w = st.wall_pairs;
  for (std::size_t k = 0; k < w.size(); ++k) {
    const double r = p.radius[w.first[k]];
    const double h = std::min(w.overlap[k], 2.0 * r);
    if (h > 0.0) v -= kPi * h * h * (3.0 * r - h) / 3.0;
  }
  return v;
}

double porosity(const State& st) { return 1.0 - solid_volume(st) / sample_box(st).volume(); }

Coordination coordination(const State& st) {
  const Particles& p = st.particles;
  const ContactSet& c = st.pairs;
  const ContactSet& w = st.wall_pairs;
  std::vector<unsigned> per(p.size(), 0);
  std::size_t contacts = 0, carrying = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.regime[k] == ContactCase::none) continue;
    ++contacts;
    ++per[c.first[k]];
    ++per[c.second[k]];
    // In reach near -3 sigma, or clamped by the no-attraction rule, a contact can carry nothing.
    if (c.force[k].dot(pair_normal(st, k)) > 0.0) ++carrying;
  }
  for (std::size_t k = 0; k < w.size(); ++k) {
    if (w.regime[k] != ContactCase::none) ++per[w.first[k]];
  }
  std::size_t n0 = 0, n1 = 0;
  for (unsigned z : per) {
    if (z == 0)
      ++n0;
    else if (z == 1)
      ++n1;
  }
  Coordination out{};
  out.contacts = contacts;
  out.rattlers = n0 + n1;
  const double n = static_cast<double>(p.size());
  out.mean = n > 0 ? 2.0 * contacts / n : 0.0;
  const double active = n - static_cast<double>(n0 + n1);
  out.mechanical = active > 0 ? (2.0 * contacts - static_cast<double>(n1)) / active : 0.0;
  out.carrying = carrying;
  out.active = n > 0 ? 2.0 * carrying / n : 0.0;
  return out;
}

CaseStatistics contact_cases(const State& st, double bin_min, double bin_max, int bins) {
  CaseStatistics out;
  out.bin_min = bin_min;
  out.bin_width = (bin_max - bin_min) / bins;
  out.bin_count.assign(static_cast<std::size_t>(bins), 0);
  out.bin_mean_force.assign(static_cast<std::size_t>(bins), 0.0);
  const ContactSet& c = st.pairs;
  std::array<double, 3> sum{};
  std::size_t active = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.regime[k] == ContactCase::none) continue;
    ++active;
    const double fn = c.force[k].dot(pair_normal(st, k));
    const int i = static_cast<int>(c.regime[k]) - 1;
    ++out.count[i];
    sum[i] += fn;
    const double sigma = pair_constants(st, c.first[k], c.second[k]).roughness;
    if (sigma > 0.0) {
      int b = static_cast<int>(std::floor((c.overlap[k] / sigma - bin_min) / out.bin_width));
      b = std::clamp(b, 0, bins - 1);
      ++out.bin_count[b];
      out.bin_mean_force[b] += fn;
    }
  }
  for (int i = 0; i < 3; ++i) {
    out.share[i] = active > 0 ? static_cast<double>(out.count[i]) / active : 0.0;
    out.mean_normal_force[i] = out.count[i] > 0 ? sum[i] / out.count[i] : 0.0;
  }
  for (int b = 0; b < bins; ++b) {
    if (out.bin_count[b] > 0) out.bin_mean_force[b] /= out.bin_count[b];
  }
  return out;
}

double unbalanced_force_ratio(const State& st) {
  const Particles& p = st.particles;
  double net = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) net += p.force[i].norm();
  double sum = 0.0;
  std::size_t n = 0;
  for (const ContactSet* c : {&st.pairs, &st.wall_pairs}) {
    for (std::size_t k = 0; k < c->size(); ++k) {
      if (c->regime[k] == ContactCase::none) continue;
      sum += c->force[k].norm();
      ++n;
    }
  }
  if (n == 0 || sum == 0.0 || p.size() == 0) return 0.0;
  return (net / static_cast<double>(p.size())) / (sum / static_cast<double>(n));
}

double kinetic_energy(const State& st) {
  const Particles& p = st.particles;
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    e += 0.5 * p.mass[i] * p.velocity[i].squaredNorm() + 0.5 * p.inertia[i] * p.angular_velocity[i].squaredNorm();
  }
  return e;
}

namespace {

// The normal force integrated over [a, b] [J]: x = a + (b - a) u^2 and 8-point Gauss-Legendre in
// u on [0, 1], which takes away the root singularity of a force that starts at `a` (Hertz's
// delta^(3/2) becomes a polynomial, integrated exactly).
double integrate_normal(const State& st, const ContactConstants& c, double a, double b) {
  static constexpr std::array<double, 4> kNode = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                                  0.9602898564975363};
  static constexpr std::array<double, 4> kWeight = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                                    0.1012285362903763};
  if (!(b > a)) return 0.0;
  const double width = b - a;
  double sum = 0.0;
  for (int i = 0; i < 4; ++i)
    for (const double u : {0.5 * (1.0 - kNode[i]), 0.5 * (1.0 + kNode[i])})
      sum += kWeight[i] * u * std::max(0.0, normal_response(st, c, a + width * u * u).force);
  return width * sum;  // 0.5 (Gauss on [0, 1]) x 2 u du
}

// One contact's elastic energy [J]: the normal force from the law's reach to `overlap`, in pieces
// between the case boundaries (0 and sigma), and the tangential spring.
double contact_energy(const State& st, const ContactConstants& c, double overlap, const Vec3& tangential,
                      double tangential_stiffness) {
  double e = 0.0, from = -c.reach;
  for (double edge : {0.0, c.roughness, overlap}) {
    const double to = std::min(edge, overlap);
    if (to > from) {
      e += integrate_normal(st, c, from, to);
      from = to;
    }
  }
  if (tangential_stiffness > 0.0) e += tangential.squaredNorm() / (2.0 * tangential_stiffness);
  return e;
}

}  // namespace

double elastic_energy(const State& st) {
  double e = 0.0;
  const ContactSet& c = st.pairs;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.regime[k] != ContactCase::none)
      e += contact_energy(st, pair_constants(st, c.first[k], c.second[k]), c.overlap[k], c.tangential[k],
                          c.tangential_stiffness[k]);
  const ContactSet& w = st.wall_pairs;
  for (std::size_t k = 0; k < w.size(); ++k)
    if (w.regime[k] != ContactCase::none)
      e += contact_energy(st, wall_constants(st, w.first[k], w.second[k]), w.overlap[k], w.tangential[k],
                          w.tangential_stiffness[k]);
  return e;
}

Vec3 momentum(const State& st) {
  const Particles& p = st.particles;
  Vec3 m = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) m += p.mass[i] * p.velocity[i];
  return m;
}

}  // namespace sdem
