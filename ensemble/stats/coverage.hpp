#pragma once
/// Coverage experiment for the bands of docs/STATISTICS.md: synthetic replicate curves with a
/// known mean, the bands sdem computes from n of them, and how often they cover the truth (the
/// mean curve for the mean and simultaneous bands, a new draw for the prediction band). Used by
/// the coverage test (tests/ensemble/test_coverage.cpp) and printed by bench/bench_coverage.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>

namespace sdem {

/// The synthetic curves on m grid points x_j = j / (m - 1):
///   Y(x) = mu(x) + offset + wiggle(x),
/// mu(x) = 0.40 - 0.05 x + 0.01 sin(3 x); offset a random shift of sd `offset_sd` (Gaussian, or a
/// centred exponential for `skewed`: skewness 2); wiggle a smooth Gaussian process of sd
/// `wiggle_sd` (a random Fourier series of `modes` terms with weights 1/k).
struct CoverageModel {
  int points = 41;
  double offset_sd = 0.01;
  double wiggle_sd = 0.01;
  int modes = 6;
  bool skewed = false;
};

struct CoverageResult {
  int n = 0;
  int replications = 0;
  double simultaneous = 0.0;   ///< share of replications whose simultaneous band covers all of mu
  double pointwise = 0.0;      ///< share of (replication, point) whose mean interval covers mu_j
  double prediction = 0.0;     ///< share of (replication, point) whose prediction interval covers a new draw
  double mean_critical = 0.0;  ///< mean critical value of the simultaneous band
  double mean_bonferroni = 0.0;
  std::map<std::string, int> methods;     ///< replications per simultaneous method
  double standard_error(double p) const;  ///< binomial standard error of a share p over the replications
};

CoverageResult coverage(const CoverageModel& model, int n, int replications, double level, std::uint64_t seed);

/// The same curves under the study's stopping rule: replicates are drawn one at a time from
/// `minimum` on, until the band (simultaneous, or the mean band when model.points = 1) is
/// nowhere wider than +-half_width, or `maximum` are drawn. Coverage of the band at the stop.
struct StoppingCoverage {
  int replications = 0;
  double coverage = 0.0;   ///< share of replications whose band at the stop covers mu
  double mean_n = 0.0;     ///< mean number of replicates at the stop
  double exhausted = 0.0;  ///< share that reached `maximum` without meeting the target
  double standard_error() const;
};
StoppingCoverage stopping_coverage(const CoverageModel& model, int minimum, int maximum, double half_width,
                                   int replications, double level, std::uint64_t seed);

/// A study grown once after a look at its pilot (docs/STATISTICS.md, "Growing a study"): one
/// scalar (the curve's first point), `pilot` replicates, then grown to the n `sdem plan` gives for
/// the target half-width from the pilot's sd (the smallest N >= pilot with
/// t_{N-1} s_pilot / sqrt(N) <= half_width, at most `maximum`), and the t-interval over all N
/// replicates, the pilot's included. `exhausted`: the share planned beyond `maximum`.
StoppingCoverage growth_coverage(const CoverageModel& model, int pilot, int maximum, double half_width,
                                 int replications, double level, std::uint64_t seed);

/// The split-conformal band (conformal.hpp) from n curves, the even ones training and the odd
/// ones calibrating as `sdem bands --kind conformal` splits them: how often it holds a fresh
/// curve at every point, against its finite-sample bounds [level, level + 1 / (m + 1)] and the
/// exact k / (m + 1) of continuous scores, and its width.
struct ConformalCoverage {
  int replications = 0;
  std::size_t calibration = 0;              ///< m
  bool defined = false;                     ///< m large enough for a finite band at `level`
  double coverage = 0.0;                    ///< share of replications whose band holds the whole fresh curve
  double exact = 0.0;                       ///< k / (m + 1)
  double upper_bound = 0.0;                 ///< level + 1 / (m + 1)
  double mean_half_width = 0.0;             ///< over points and replications
  double mean_prediction_half_width = 0.0;  ///< the pointwise prediction-t band's, from all n curves
  double standard_error() const;
};
ConformalCoverage conformal_coverage(const CoverageModel& model, int n, int replications, double level,
                                     std::uint64_t seed);

}  // namespace sdem
