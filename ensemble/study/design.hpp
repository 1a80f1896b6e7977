#pragma once
/// Designs beyond grids (docs/STUDY.md, "design"): a table of points, or a space-filling design
/// over ranges of parameters: Sobol' (Joe & Kuo's direction numbers, optionally scrambled), Halton,
/// or a Latin hypercube. Every design is deterministic from the study seed. The points of the unit
/// cube are mapped onto each parameter's range, linearly or on a log scale.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace sdem {

/// The most parameters a Sobol' design takes (the direction numbers sdem carries).
inline constexpr int kMaxSobolDimensions = 21;

/// One parameter of a space-filling design: a JSON pointer into the normalised study, its range.
struct DesignRange {
  std::string path;
  double low = 0.0, high = 1.0;
  bool log = false;  ///< log scale: points uniform in ln x (low > 0)
};

struct Design {
  enum class Kind { points, sobol, halton, latin_hypercube };
  Kind kind = Kind::points;
  std::vector<nlohmann::json> table;  ///< Kind::points: each point {pointer: value}
  int points = 0;                     ///< the space-filling designs: N
  std::vector<DesignRange> ranges;    ///< sorted by path
  bool scramble = false;              ///< Sobol': a random linear matrix scramble and digital shift
};

/// The name of a design's kind in a study file: "points", "sobol", "halton", "latin-hypercube".
std::string design_kind_name(Design::Kind kind);

/// The first n points of the unscrambled Sobol' sequence in d <= kMaxSobolDimensions dimensions,
/// in Gray-code order (the first point is the origin, kept), or scrambled (Matoušek's linear matrix
/// scramble and a digital shift, from `seed`), which keeps the net property. Row-major n x d.
std::vector<double> sobol_points(int n, int d, bool scramble, std::uint64_t seed);
/// The first n points of the Halton sequence (bases the first d primes; index 0 first, the origin).
std::vector<double> halton_points(int n, int d);
/// A Latin hypercube of n points: in each dimension one point in each of the n strata
/// [k/n, (k+1)/n), uniform within it, the strata in a random order from `seed`.
std::vector<double> latin_hypercube_points(int n, int d, std::uint64_t seed);

/// The design's points as parameter objects {pointer: value}, in order.
std::vector<nlohmann::json> design_points(const Design& design, std::uint64_t seed);

}  // namespace sdem
