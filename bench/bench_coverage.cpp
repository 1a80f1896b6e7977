// Coverage of sdem's bands on synthetic curves with a known mean (docs/STATISTICS.md): for
// n in {2, 3, 5, 10, 30, 100}, the share of replications whose simultaneous band covers the whole
// mean curve, the pointwise coverage of the mean band and of the prediction band, and the
// simultaneous method used; then the coverage at the stop of the study's stopping rule, and of a
// study grown once to the n planned from its pilot.
//   build/bench_coverage [replications = 4000] [points = 41]
#include "ensemble/io/random_stream.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/stats/components.hpp"
#include "ensemble/stats/conformal.hpp"
#include "ensemble/stats/coverage.hpp"
#include "ensemble/stats/stats.hpp"

#include <cmath>
#include <vector>

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  const int replications = argc > 1 ? std::atoi(argv[1]) : 4000;
  const int points = argc > 2 ? std::atoi(argv[2]) : 41;
  std::printf(
      "| variant | n | simultaneous | +- se | pointwise mean | prediction | mean c | Bonferroni c | methods |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (bool skewed : {false, true}) {
    for (int n : {2, 3, 5, 10, 30, 100}) {
      sdem::CoverageModel model;
      model.points = points;
      model.skewed = skewed;
      const sdem::CoverageResult r = sdem::coverage(model, n, replications, 0.95, 2024);
      std::string methods;
      for (const auto& [name, count] : r.methods)
        methods += (methods.empty() ? "" : ", ") + name + " " + std::to_string(count);
      std::printf("| %s | %d | %.4f | %.4f | %.4f | %.4f | %.3f | %.3f | %s |\n", skewed ? "skewed" : "gaussian", n,
                  r.simultaneous, r.standard_error(r.simultaneous), r.pointwise, r.prediction, r.mean_critical,
                  r.mean_bonferroni, methods.c_str());
    }
  }
  // The stopping rule: targets that need about 5, 10 and 30 replicates on average (sd of a
  // point 0.01 * sqrt(2); simultaneous over the curve, or the t-interval of one scalar).
  std::printf(
      "\n| stopping on | minimum | target half-width | mean n at the stop | coverage at the stop | +- se | max reached "
      "|\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (int curve_points : {1, points}) {
    for (int minimum : {3, 10}) {
      for (double target : {0.016, 0.011, 0.0055}) {
        sdem::CoverageModel model;
        model.points = curve_points;
        const double h = curve_points > 1 ? target * 1.3 : target;
        const sdem::StoppingCoverage r = sdem::stopping_coverage(model, minimum, 200, h, replications / 2, 0.95, 99);
        std::printf("| %s | %d | %.4g | %.1f | %.4f | %.4f | %.3f |\n",
                    curve_points > 1 ? "curve, simultaneous" : "scalar, mean", minimum, h, r.mean_n, r.coverage,
                    r.standard_error(), r.exhausted);
      }
    }
  }
  // A study grown once after its pilot (sdem plan's n from the pilot's sd), the interval over
  // every replicate: the same scalar targets, pilots of 3, 5 and 10.
  std::printf(
      "\n| grown from a pilot of | target half-width | mean n after growing | coverage | +- se | planned past 200 |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (int pilot : {3, 5, 10}) {
    for (double target : {0.016, 0.011, 0.0055}) {
      const sdem::StoppingCoverage r =
          sdem::growth_coverage(sdem::CoverageModel{}, pilot, 200, target, replications / 2, 0.95, 77);
      std::printf("| %d | %.4g | %.1f | %.4f | %.4f | %.3f |\n", pilot, target, r.mean_n, r.coverage,
                  r.standard_error(), r.exhausted);
    }
  }
  // A share near its bound, as the case shares are: per realisation the fraction of K = 200
  // contacts in a case, each in it with probability p (binomial; a DEM share is a ratio of
  // correlated counts, the binomial is only a model of its spread). The t-interval of the mean
  // clipped to [0, 1] (the same coverage as unclipped: the true p lies in [0, 1]).
  std::printf("\n| p | n | covers | +- se | clipped | every realisation 0 |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (double p : {0.001, 0.005, 0.02, 0.1}) {
    for (int n : {3, 5, 10, 30}) {
      sdem::RandomStream rs(11, static_cast<std::uint32_t>(p * 1e4), static_cast<std::uint32_t>(n),
                            sdem::StreamId::other);
      const int reps = replications / 2, contacts = 200;
      int covered = 0, clipped = 0, zero = 0;
      std::vector<double> x(n);
      for (int k = 0; k < reps; ++k) {
        for (double& v : x) {
          int in = 0;
          for (int c = 0; c < contacts; ++c) in += rs.uniform() < p;
          v = static_cast<double>(in) / contacts;
        }
        sdem::SampleStats st = sdem::sample_stats(x, 0.95);
        clipped += sdem::clip_to_range(st.lower, st.upper, sdem::Range::unit_interval);
        zero += st.mean == 0.0;
        covered += st.lower <= p && p <= st.upper;
      }
      std::printf("| %g | %d | %.4f | %.4f | %.3f | %.3f |\n", p, n, double(covered) / reps,
                  std::sqrt(0.95 * 0.05 / reps), double(clipped) / reps, double(zero) / reps);
    }
  }
  // Variance components of a nested replication (y = 0.4 + a_p + e_pd, Gaussian): the coverage of
  // the two intervals, and how often the between estimate is negative (reported as 0).
  std::printf(
      "\n| packings | draws | sigma_b^2 / sigma_w^2 | within covers | between covers | +- se | negative between |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (int packings : {4, 10, 30}) {
    for (int draws : {2, 3, 5}) {
      for (double ratio : {0.25, 1.0, 4.0}) {
        const double sw = 0.01, sb = sw * std::sqrt(ratio);
        sdem::RandomStream rs(7, static_cast<std::uint32_t>(packings * 100 + draws),
                              static_cast<std::uint32_t>(ratio * 100), sdem::StreamId::other);
        const int reps = replications / 2;
        int within = 0, between = 0, negative = 0;
        std::vector<std::vector<double>> y(packings, std::vector<double>(draws));
        for (int k = 0; k < reps; ++k) {
          for (auto& p : y) {
            const double a = sb * rs.normal();
            for (double& v : p) v = 0.4 + a + sw * rs.normal();
          }
          const sdem::VarianceComponents c = sdem::nested_components(y);
          within += c.within_lower <= sw * sw && sw * sw <= c.within_upper;
          between += c.between_lower <= sb * sb && sb * sb <= c.between_upper;
          negative += c.between_truncated;
        }
        const double pw = double(within) / reps, pb = double(between) / reps;
        std::printf("| %d | %d | %g | %.4f | %.4f | %.4f | %.3f |\n", packings, draws, ratio, pw, pb,
                    std::sqrt(0.95 * 0.05 / reps), double(negative) / reps);
      }
    }
  }
  // The split-conformal band for a new specimen's whole curve (the even replicates train, the odd
  // calibrate): its coverage against the finite-sample bounds, and its width against the
  // pointwise prediction-t band's.
  std::printf(
      "\n| variant | level | n | m | coverage | +- se | exact k/(m+1) | bounds | half-width | pointwise prediction "
      "half-width |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (bool skewed : {false, true})
    for (double level : {0.9, 0.95})
      for (int n : {20, 40, 100}) {
        sdem::CoverageModel model;
        model.points = points;
        model.skewed = skewed;
        const sdem::ConformalCoverage r = sdem::conformal_coverage(model, n, replications, level, 2026);
        if (!r.defined) {
          std::printf("| %s | %.2f | %d | %zu | undefined (m < %zu) | | | | | |\n", skewed ? "skewed" : "gaussian",
                      level, n, r.calibration, sdem::conformal_min_calibration(level));
          continue;
        }
        std::printf("| %s | %.2f | %d | %zu | %.4f | %.4f | %.4f | [%.3f, %.4f] | %.4f | %.4f |\n",
                    skewed ? "skewed" : "gaussian", level, n, r.calibration, r.coverage, r.standard_error(), r.exact,
                    level, r.upper_bound, r.mean_half_width, r.mean_prediction_half_width);
      }
  return 0;
}
