// Coverage of sdem's bands on synthetic curves with a known mean (docs/STATISTICS.md): for
// n in {2, 3, 5, 10, 30, 100}, the share of replications whose simultaneous band covers the whole
// mean curve, the pointwise coverage of the mean band and of the prediction band, and the
// simultaneous method used; then the coverage at the stop of the study's stopping rule, and of a
// study grown once to the n planned from its pilot.
//   build/bench_coverage [replications = 4000] [points = 41]
#include "ensemble/stats/coverage.hpp"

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
  return 0;
}
