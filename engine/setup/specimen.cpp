#include "engine/setup/specimen.hpp"

#include "engine/core/error.hpp"

#include <boost/math/distributions/lognormal.hpp>
#include <boost/math/distributions/normal.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace sdem {
namespace {

// Lognormal with the given mean and relative sd: sigma_ln^2 = ln(1 + c^2), mu_ln = ln m - s^2/2.
boost::math::lognormal_distribution<double> lognormal_of(double mean, double relative_sd) {
  const double s2 = std::log1p(relative_sd * relative_sd);
  return boost::math::lognormal_distribution<double>(std::log(mean) - 0.5 * s2, std::sqrt(s2));
}

}  // namespace

void validate(const SizeSpec& s) {
  auto fail = [&](const std::string& field, const std::string& rule, double got) {
    throw InputError(field + ": " + rule + " (got " + to_text(got) + ")");
  };
  switch (s.kind) {
    case SizeDistribution::gaussian:
      if (!(s.relative_sd >= 0.0 && s.relative_sd < 1.0)) fail("relative_sd", "must be in [0, 1)", s.relative_sd);
      if (s.relative_sd * s.truncation_sds >= 1.0)
        fail("truncation_sds", "must keep the smallest radius positive: relative_sd x truncation_sds < 1",
             s.relative_sd * s.truncation_sds);
      break;
    case SizeDistribution::lognormal:  // the bounds below are all it needs
      break;
    case SizeDistribution::uniform:
      if (!(s.min > 0.0)) fail("min", "must be > 0 m", s.min);
      if (!(s.max >= s.min)) fail("max", "must be >= min", s.max);
      break;
    case SizeDistribution::table: {
      if (s.table_radius.empty() || s.table_radius.size() != s.table_fraction.size())
        throw InputError("table: needs radii and fractions of the same, non-zero length");
      double total = 0.0;
      for (std::size_t i = 0; i < s.table_radius.size(); ++i) {
        if (!(s.table_radius[i] > 0.0))
          fail("table/" + std::to_string(i) + "/radius", "must be > 0 m", s.table_radius[i]);
        if (!(s.table_fraction[i] >= 0.0))
          fail("table/" + std::to_string(i) + "/fraction", "must be >= 0", s.table_fraction[i]);
        total += s.table_fraction[i];
      }
      if (!(total > 0.0)) throw InputError("table: the fractions must not all be zero");
      break;
    }
  }
  check_parameters(s);  // the bounds every distribution shares (mean > 0, truncation_sds > 0, ...)
}

double draw_radius(const SizeSpec& s, double u) {
  switch (s.kind) {
    case SizeDistribution::gaussian: {
      if (s.relative_sd == 0.0) return s.mean;
      // Truncated normal by inversion: r = m + sd Phi^-1(Phi(-k) + u (Phi(k) - Phi(-k))).
      const boost::math::normal_distribution<double> n;
      const double lo = boost::math::cdf(n, -s.truncation_sds), hi = boost::math::cdf(n, s.truncation_sds);
      return s.mean * (1.0 + s.relative_sd * boost::math::quantile(n, lo + u * (hi - lo)));
    }
    case SizeDistribution::lognormal:
      if (s.relative_sd == 0.0) return s.mean;
      return boost::math::quantile(lognormal_of(s.mean, s.relative_sd), u);
    case SizeDistribution::uniform:
      return s.min + u * (s.max - s.min);
    case SizeDistribution::table: {
      const double total = std::accumulate(s.table_fraction.begin(), s.table_fraction.end(), 0.0);
      double acc = 0.0;
      for (std::size_t i = 0; i < s.table_radius.size(); ++i) {
        acc += s.table_fraction[i] / total;
        if (u < acc) return s.table_radius[i];
      }
      return s.table_radius.back();
    }
  }
  return s.mean;
}

double radius_cdf(const SizeSpec& s, double r) {
  switch (s.kind) {
    case SizeDistribution::gaussian: {
      const boost::math::normal_distribution<double> n;
      const double lo = boost::math::cdf(n, -s.truncation_sds), hi = boost::math::cdf(n, s.truncation_sds);
      const double z = std::clamp((r / s.mean - 1.0) / s.relative_sd, -s.truncation_sds, s.truncation_sds);
      return (boost::math::cdf(n, z) - lo) / (hi - lo);
    }
    case SizeDistribution::lognormal:
      return r <= 0.0 ? 0.0 : boost::math::cdf(lognormal_of(s.mean, s.relative_sd), r);
    case SizeDistribution::uniform:
      return std::clamp((r - s.min) / (s.max - s.min), 0.0, 1.0);
    case SizeDistribution::table: {
      const double total = std::accumulate(s.table_fraction.begin(), s.table_fraction.end(), 0.0);
      double acc = 0.0;
      for (std::size_t i = 0; i < s.table_radius.size(); ++i)
        if (s.table_radius[i] <= r) acc += s.table_fraction[i] / total;
      return acc;
    }
  }
  return 0.0;
}

Specimen generate_specimen(const SpecimenSpec& spec, const UniformSource& sizes, const UniformSource& positions,
                           const UniformSource& roughness) {
  try {
    validate(spec.sizes);
  } catch (const InputError& e) {
    throw InputError(std::string("sizes/") + e.what());
  }
  check_parameters(spec.roughness, "roughness");
  if (spec.count == 0) throw InputError("count: must be > 0");
  if (!(spec.solid_fraction > 0.0 && spec.solid_fraction < 0.74))
    throw InputError("solid_fraction: must be in (0, 0.74) (got " + to_text(spec.solid_fraction) + ")");
  for (int q = 0; q < 3; ++q) {
    if (!(spec.aspect[q] > 0.0)) throw InputError("aspect: every proportion must be > 0");
  }

  // Radii and roughness factors: one number of their own stream per sphere, in sphere order.
  std::vector<double> radius(spec.count), factor(spec.count, 1.0);
  for (std::size_t i = 0; i < spec.count; ++i) radius[i] = draw_radius(spec.sizes, sizes());
  if (spec.roughness.cv > 0.0) {
    const auto f = lognormal_of(1.0, spec.roughness.cv);
    for (std::size_t i = 0; i < spec.count; ++i) factor[i] = boost::math::quantile(f, roughness());
  }
  double solid = 0.0, r_max = 0.0;
  for (double r : radius) {
    solid += 4.0 / 3.0 * kPi * r * r * r;
    r_max = std::max(r_max, r);
  }
  // Box of the requested proportions holding the solid at the requested fraction.
  const double scale = std::cbrt(solid / spec.solid_fraction / spec.aspect.prod());
  Specimen out;
  out.box_hi = scale * spec.aspect;

  // Random sequential placement, largest first, with a cell grid for the overlap checks.
  std::vector<std::size_t> order(spec.count);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return radius[a] > radius[b]; });
  const double cell = 2.0 * r_max;
  std::array<long, 3> n{};
  for (int q = 0; q < 3; ++q) n[q] = std::max(1L, static_cast<long>(out.box_hi[q] / cell));
  auto key = [&](long x, long y, long z) { return (z * n[1] + y) * n[0] + x; };
  std::unordered_map<long, std::vector<std::size_t>> grid;
  std::vector<Vec3> x(spec.count);
  for (std::size_t placed = 0; placed < spec.count; ++placed) {
    const std::size_t i = order[placed];
    const double r = radius[i];
    bool done = false;
    for (std::size_t attempt = 0; attempt < spec.max_attempts_per_sphere && !done; ++attempt) {
      Vec3 c;
      for (int q = 0; q < 3; ++q) {
        const double u = positions();
        c[q] = spec.periodic[q] ? u * out.box_hi[q] : r + u * (out.box_hi[q] - 2.0 * r);
      }
      long ci[3];
      for (int q = 0; q < 3; ++q) ci[q] = std::clamp(static_cast<long>(c[q] / out.box_hi[q] * n[q]), 0L, n[q] - 1);
      bool free = true;
      for (long dz = -1; dz <= 1 && free; ++dz)
        for (long dy = -1; dy <= 1 && free; ++dy)
          for (long dx = -1; dx <= 1 && free; ++dx) {
            long cc[3] = {ci[0] + dx, ci[1] + dy, ci[2] + dz};
            bool skip = false;
            for (int q = 0; q < 3; ++q) {
              if (cc[q] < 0 || cc[q] >= n[q]) {
                if (!spec.periodic[q]) skip = true;
                cc[q] = (cc[q] + n[q]) % n[q];
              }
            }
            if (skip) continue;
            const auto it = grid.find(key(cc[0], cc[1], cc[2]));
            if (it == grid.end()) continue;
            for (std::size_t j : it->second) {
              Vec3 d = c - x[j];
              for (int q = 0; q < 3; ++q)
                if (spec.periodic[q]) d[q] -= out.box_hi[q] * std::nearbyint(d[q] / out.box_hi[q]);
              if (d.squaredNorm() < (r + radius[j]) * (r + radius[j])) {
                free = false;
                break;
              }
            }
          }
      if (!free) continue;
      x[i] = c;
      grid[key(ci[0], ci[1], ci[2])].push_back(i);
      done = true;
    }
    if (!done) {
      double reached = 0.0;
      for (std::size_t k = 0; k < placed; ++k) reached += 4.0 / 3.0 * kPi * std::pow(radius[order[k]], 3);
      throw InputError("solid_fraction: " + to_text(spec.solid_fraction) +
                       " cannot be reached by random placement (stuck at " + to_text(reached / out.box_hi.prod()) +
                       " after placing " + std::to_string(placed) + " of " + std::to_string(spec.count) +
                       " spheres); use a looser initial fraction (0.35 or less) and let the isotropic "
                       "compression densify the specimen");
    }
  }
  out.particles.reserve(spec.count);
  for (std::size_t i = 0; i < spec.count; ++i) {
    out.particles.add(static_cast<Index>(i), x[i], radius[i], spec.density, spec.material,
                      spec.roughness.relative * radius[i] * factor[i]);
  }
  return out;
}

}  // namespace sdem
