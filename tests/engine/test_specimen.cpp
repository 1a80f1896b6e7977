// Specimen generation: radius samples against their distribution (Kolmogorov-Smirnov at 1 %),
// no overlaps after placement (brute force), the requested solid fraction, and independent
// random streams.
#include "engine/core/error.hpp"
#include "engine/setup/specimen.hpp"
#include "ensemble/io/random_stream.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

using namespace sdem;

namespace {

UniformSource spec_stream(std::uint64_t seed, StreamId id) {
  auto s = std::make_shared<RandomStream>(seed, 0, 0, id);
  return [s] { return s->uniform(); };
}

// Kolmogorov-Smirnov statistic of a sample against a continuous CDF.
template <class Cdf>
double ks_statistic(std::vector<double> x, Cdf cdf) {
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double d = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double f = cdf(x[i]);
    d = std::max({d, (i + 1) / n - f, f - i / n});
  }
  return d;
}

// Critical value of the KS statistic at significance 0.01 for large n: K_0.99 / sqrt(n), with
// K_0.99 = 1.6276 the 99 % quantile of the Kolmogorov distribution.
double ks_critical_1pct(std::size_t n) { return 1.6276 / std::sqrt(static_cast<double>(n)); }

}  // namespace

TEST_CASE("Radius samples follow their distribution (KS test at 1 %)", "[setup][specimen]") {
  SizeSpec gaussian;  // the paper's: mean 1.5 cm, relative deviation 0.25, truncated at +-2 sd
  SizeSpec lognormal;
  lognormal.kind = SizeDistribution::lognormal;
  lognormal.mean = 0.01;
  lognormal.relative_sd = 0.4;
  SizeSpec uniform;
  uniform.kind = SizeDistribution::uniform;
  uniform.min = 0.002;
  uniform.max = 0.005;
  int which = 0;
  for (const SizeSpec* spec : {&gaussian, &lognormal, &uniform}) {
    INFO("distribution " << which);
    const UniformSource u = spec_stream(100 + which++, StreamId::sizes);
    std::vector<double> r(5000);
    for (double& x : r) x = draw_radius(*spec, u());
    CHECK(ks_statistic(r, [&](double v) { return radius_cdf(*spec, v); }) < ks_critical_1pct(r.size()));
    if (spec == &gaussian) {
      CHECK(*std::min_element(r.begin(), r.end()) >= 0.0075);
      CHECK(*std::max_element(r.begin(), r.end()) <= 0.0225);
    }
  }
  // The truncated Gaussian's CDF itself: at the mean 1/2 (symmetry), at the bounds 0 and 1.
  CHECK(radius_cdf(gaussian, 0.015) == Approx(0.5).margin(1e-12));
  CHECK(radius_cdf(gaussian, 0.0075) == Approx(0.0).margin(1e-12));
  CHECK(radius_cdf(gaussian, 0.0225) == Approx(1.0).margin(1e-12));
}

TEST_CASE("A discrete size table is sampled in its proportions", "[setup][specimen]") {
  SizeSpec t;
  t.kind = SizeDistribution::table;
  t.table_radius = {0.001, 0.002, 0.004};
  t.table_fraction = {2.0, 1.0, 1.0};
  const UniformSource u = spec_stream(7, StreamId::sizes);
  const int n = 20000;
  int small = 0;
  for (int i = 0; i < n; ++i) small += draw_radius(t, u()) == 0.001;
  // Binomial(n, 1/2): sd = sqrt(n)/2 = 71; allow 4 sd.
  CHECK(std::abs(small - n / 2) < 4 * 71);
}

TEST_CASE("Placement leaves no overlaps and gives the requested solid fraction", "[setup][specimen]") {
  const bool periodic_lateral = GENERATE(false, true);
  SpecimenSpec spec;
  spec.count = 800;
  spec.solid_fraction = 0.3;
  spec.periodic = {periodic_lateral, periodic_lateral, false};
  spec.roughness.relative = 0.005;
  const Specimen s = generate_specimen(spec, spec_stream(1, StreamId::sizes), spec_stream(1, StreamId::positions),
                                       spec_stream(1, StreamId::roughness));
  const Particles& p = s.particles;
  REQUIRE(p.size() == 800);
  const Vec3 l = s.box_hi - s.box_lo;
  CHECK(l[2] / l[0] == Approx(2.0));
  double solid = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) solid += 4.0 / 3.0 * kPi * std::pow(p.radius[i], 3);
  CHECK(solid / l.prod() == Approx(0.3).epsilon(1e-12));
  std::size_t overlaps = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int q = 0; q < 3; ++q) {
      if (!spec.periodic[q]) {
        CHECK(p.position[i][q] - p.radius[i] >= s.box_lo[q]);
        CHECK(p.position[i][q] + p.radius[i] <= s.box_hi[q]);
      }
    }
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      Vec3 d = p.position[i] - p.position[j];
      for (int q = 0; q < 3; ++q)
        if (spec.periodic[q]) d[q] -= l[q] * std::nearbyint(d[q] / l[q]);
      if (d.norm() < p.radius[i] + p.radius[j]) ++overlaps;
    }
  }
  CHECK(overlaps == 0);
  for (std::size_t i = 0; i < p.size(); ++i) CHECK(p.roughness[i] == Approx(0.005 * p.radius[i]));
}

TEST_CASE("Random streams are independent as documented", "[setup][specimen]") {
  SpecimenSpec spec;
  spec.count = 300;
  spec.roughness.relative = 0.01;
  spec.roughness.cv = 0.3;
  auto make = [&](std::uint64_t s_sizes, std::uint64_t s_pos, std::uint64_t s_rough, double relative) {
    SpecimenSpec sp = spec;
    sp.roughness.relative = relative;
    return generate_specimen(sp, spec_stream(s_sizes, StreamId::sizes), spec_stream(s_pos, StreamId::positions),
                             spec_stream(s_rough, StreamId::roughness));
  };
  const Specimen base = make(1, 1, 1, 0.01);
  // Another roughness level or roughness stream: the same sizes and positions (paired design).
  for (const Specimen& other : {make(1, 1, 1, 0.001), make(1, 1, 2, 0.01)}) {
    CHECK(other.particles.radius == base.particles.radius);
    CHECK(other.particles.position == base.particles.position);
  }
  CHECK(make(1, 1, 2, 0.01).particles.roughness != base.particles.roughness);
  // Another positions stream: the same sizes and roughness, other positions.
  const Specimen moved = make(1, 2, 1, 0.01);
  CHECK(moved.particles.radius == base.particles.radius);
  CHECK(moved.particles.roughness == base.particles.roughness);
  CHECK(moved.particles.position != base.particles.position);
  // The roughness factor: lognormal with mean 1 and the requested CV (3 standard errors).
  std::vector<double> f;
  for (std::size_t i = 0; i < base.particles.size(); ++i)
    f.push_back(base.particles.roughness[i] / (0.01 * base.particles.radius[i]));
  double mean = 0.0, var = 0.0;
  for (double v : f) mean += v / f.size();
  for (double v : f) var += (v - mean) * (v - mean) / (f.size() - 1);
  CHECK(std::abs(mean - 1.0) < 3.0 * 0.3 / std::sqrt(300.0));
  CHECK(std::sqrt(var) == Approx(0.3).epsilon(0.2));
}

TEST_CASE("Specimen bad input: impossible fraction, bad distributions", "[setup][specimen][input]") {
  SpecimenSpec spec;
  spec.count = 400;
  spec.solid_fraction = 0.6;
  spec.max_attempts_per_sphere = 2000;
  CHECK_THROWS_WITH(generate_specimen(spec, spec_stream(1, StreamId::sizes), spec_stream(1, StreamId::positions),
                                      spec_stream(1, StreamId::roughness)),
                    Catch::StartsWith("solid_fraction: 0.6 cannot be reached by random placement") &&
                        Catch::Contains("use a looser initial fraction"));
  spec.solid_fraction = 0.8;
  CHECK_THROWS_WITH(generate_specimen(spec, spec_stream(1, StreamId::sizes), spec_stream(1, StreamId::positions),
                                      spec_stream(1, StreamId::roughness)),
                    "solid_fraction: must be in (0, 0.74) (got 0.8)");
  SizeSpec bad;
  bad.relative_sd = 0.6;  // truncation at 2 sd would reach a negative radius
  CHECK_THROWS_WITH(validate(bad),
                    "truncation_sds: must keep the smallest radius positive: relative_sd x "
                    "truncation_sds < 1 (got 1.2)");
  bad.relative_sd = -0.1;
  CHECK_THROWS_WITH(validate(bad), "relative_sd: must be in [0, 1) (got -0.1)");
  SizeSpec table;
  table.kind = SizeDistribution::table;
  table.table_radius = {0.001};
  table.table_fraction = {0.5, 0.5};
  CHECK_THROWS_WITH(validate(table), "table: needs radii and fractions of the same, non-zero length");
}
