// Coverage of sdem's bands on synthetic curves with a known mean (docs/STATISTICS.md): for
// n in {2, 3, 5, 10, 30, 100}, the share of replications whose simultaneous band covers the whole
// mean curve, the pointwise coverage of the mean band and of the prediction band, and the
// simultaneous method used.
//   build/bench_coverage [replications = 4000] [points = 41]
#include "ensemble/stats/coverage.hpp"

#include <cstdio>
#include <cstdlib>
#include <string>

int main(int argc, char** argv) {
  const int replications = argc > 1 ? std::atoi(argv[1]) : 4000;
  const int points = argc > 2 ? std::atoi(argv[2]) : 41;
  std::printf("| variant | n | simultaneous | +- se | pointwise mean | prediction | mean c | Bonferroni c | methods |\n");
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
  return 0;
}
