#pragma once
/// Specimen generation: radii from a size distribution, per-particle roughness, and random
/// non-overlapping placement in a box at a given initial solid fraction. Randomness comes in as
/// named uniform streams (sizes, positions, roughness), so that a study can keep sizes and
/// positions fixed while it varies the roughness (paired comparisons). docs/PHYSICS.md,
/// "Specimen generation".
#include "engine/core/parameter.hpp"
#include "engine/core/types.hpp"
#include "engine/particles/particles.hpp"

#include <array>
#include <functional>
#include <string>
#include <vector>

namespace sdem {

/// A source of uniform numbers in (0, 1).
using UniformSource = std::function<double()>;

enum class SizeDistribution { gaussian, lognormal, uniform, table };
inline constexpr std::array<std::string_view, 4> kSizeDistributionNames = {"gaussian", "lognormal", "uniform", "table"};

struct SizeSpec {
  SizeDistribution kind = SizeDistribution::gaussian;
  double mean = 0.015;                 ///< mean radius [m] (gaussian, lognormal)
  double relative_sd = 0.25;           ///< sd / mean [-] (gaussian, lognormal)
  double truncation_sds = 2.0;         ///< gaussian truncated at mean +- this many sd [-]
  double min = 0.0, max = 0.0;         ///< uniform radii in [min, max] [m]
  std::vector<double> table_radius;    ///< table: radii [m]
  std::vector<double> table_fraction;  ///< table: number fractions (normalised) [-]

  /// The scalar parameters by name (engine/core/parameter.hpp); the table is a list of its own.
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.choice("distribution", s.kind, kSizeDistributionNames, "the radius distribution");
    v.number("mean", s.mean, "m", Bound::above(0.0), "mean radius (gaussian, lognormal)");
    v.number("relative_sd", s.relative_sd, "-", Bound::at_least(0.0), "sd / mean (gaussian: < 1; lognormal: any >= 0)");
    v.number("truncation_sds", s.truncation_sds, "-", Bound::above(0.0),
             "gaussian truncated at mean +- this many sd; relative_sd x truncation_sds < 1");
    v.number("min", s.min, "m", Bound::at_least(0.0), "uniform radii in [min, max], min > 0");
    v.number("max", s.max, "m", Bound::at_least(0.0), "uniform radii in [min, max]");
  }
};

/// Checks what each distribution needs (InputError "FIELD: ...", FIELD a member's name or
/// "table/I/radius").
void validate(const SizeSpec& s);
/// One radius [m] per uniform number.
double draw_radius(const SizeSpec& s, double u);
/// The cumulative distribution of the radius (for goodness-of-fit tests) [-].
double radius_cdf(const SizeSpec& s, double r);

struct RoughnessSpec {
  double relative = 0.0;  ///< sigma_r: sigma_i = sigma_r R_i f_i [-] (0 = smooth)
  double cv = 0.0;        ///< coefficient of variation of the lognormal factor f_i (mean 1) [-]

  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.number("relative", s.relative, "-", Bound::at_least(0.0, " (sigma_i / R_i)"),
             "sigma_r: sigma_i = sigma_r R_i f_i, the RMS roughness of sphere i (0 = smooth)");
    v.number("cv", s.cv, "-", Bound::at_least(0.0), "coefficient of variation of the lognormal factor f_i (mean 1)");
  }
};

struct SpecimenSpec {
  std::size_t count = 1000;  ///< number of spheres
  SizeSpec sizes;
  RoughnessSpec roughness;
  Vec3 aspect = Vec3(1.0, 1.0, 2.0);  ///< box proportions (scaled to the solid fraction)
  double solid_fraction = 0.35;       ///< initial solid fraction of the generation box [-]
  std::array<bool, 3> periodic{};     ///< periodic axes (spheres may cross those faces)
  double density = 2650.0;            ///< [kg/m^3]
  Index material = 0;
  std::size_t max_attempts_per_sphere = 20000;
};

struct Specimen {
  Particles particles;
  Vec3 box_lo = Vec3::Zero();  ///< generation box [m]
  Vec3 box_hi = Vec3::Zero();  ///< [m]
};

/// Draws count radii (sizes stream), the roughness factors (roughness stream) and positions
/// (positions stream, largest spheres first) and returns the specimen. Sphere i keeps the i-th
/// radius and roughness whatever the positions. Throws InputError when the solid fraction
/// cannot be reached by random placement.
Specimen generate_specimen(const SpecimenSpec& spec, const UniformSource& sizes, const UniformSource& positions,
                           const UniformSource& roughness);

}  // namespace sdem
