// The split-conformal band (issue 36, item 3; docs/STATISTICS.md, "Conformal band"): the band of
// a small example by hand, its finite-sample coverage on synthetic curves (Gaussian and skewed),
// and `bands --kind conformal` on a database: defined from 38 realisations at 95 %, undefined
// below with the count it needs.
#include "ensemble/stats/conformal.hpp"
#include "ensemble/stats/coverage.hpp"

#include "tests/cli_support.hpp"

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <string>

using namespace sdem;
using nlohmann::json;

TEST_CASE("A conformal band by hand: centre, modulation, the k-th score", "[stats][conformal]") {
  CHECK(conformal_min_calibration(0.95) == 19);
  CHECK(conformal_min_calibration(0.90) == 9);
  CHECK(conformal_min_calibration(0.80) == 4);
  // Training curves (1, 2) and (3, 2): centre (2, 2), sd (sqrt 2, 0) -> the flat point takes the
  // smallest positive sd, sqrt 2. Four calibration curves at level 0.8: k = ceil(5 x 0.8) = 4.
  Eigen::MatrixXd t(2, 2), c(4, 2);
  t << 1, 2, 3, 2;
  c << 2, 2, 2.5, 2, 2, 4, 0, 2;  // scores 0, 0.5/sqrt2, 2/sqrt2, 2/sqrt2
  const ConformalBand b = conformal_band(t, c, 0.8);
  REQUIRE(b.defined);
  CHECK(b.rank == 4);
  CHECK(b.radius == Approx(2.0 / std::sqrt(2.0)));
  CHECK(b.lower[0] == Approx(0.0));
  CHECK(b.upper[1] == Approx(4.0));
  // Three calibration curves: k = ceil(4 x 0.8) = 4 > 3, no finite band.
  const ConformalBand none = conformal_band(t, c.topRows(3), 0.8);
  CHECK_FALSE(none.defined);
}

TEST_CASE("The conformal band holds a new curve within its finite-sample bounds", "[stats][conformal]") {
  // 1,000 replications of each: the coverage must lie in [level, level + 1/(m + 1)] within 3
  // standard errors (and near k/(m + 1), its exact value for continuous scores).
  for (const bool skewed : {false, true})
    for (const auto& [level, n] : {std::pair{0.95, 40}, std::pair{0.90, 20}, std::pair{0.90, 100}}) {
      CoverageModel model;
      model.skewed = skewed;
      const ConformalCoverage r = conformal_coverage(model, n, 1000, level, 77);
      INFO((skewed ? "skewed" : "gaussian") << " level " << level << " n " << n << ": " << r.coverage);
      REQUIRE(r.defined);
      const double se = std::sqrt(r.exact * (1.0 - r.exact) / r.replications);
      CHECK(r.coverage >= level - 3.0 * se);
      CHECK(r.coverage <= r.upper_bound + 3.0 * se);
      CHECK(std::abs(r.coverage - r.exact) < 3.0 * se);
      CHECK(r.mean_half_width > r.mean_prediction_half_width);  // a whole curve, not one point
    }
  CHECK_FALSE(conformal_coverage(CoverageModel{}, 20, 10, 0.95, 1).defined);
}

TEST_CASE("bands --kind conformal: defined from 38 realisations at 95 %, else the count it needs",
          "[ensemble][conformal][cli][slow]") {
  const std::string dir = test::scratch_dir("conformal", "bands");
  std::ifstream in(SDEM_TEST_DATA "/studies/quick.json");
  json doc = json::parse(in);
  doc["realisations"] = 38;
  doc["sweep"] = {{"/roughness/relative", {0.005}}};
  const std::string study = dir + "/study.json", db = dir + "/r.db";
  std::ofstream(study) << doc.dump(2);
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 0);
  const test::CliResult ok =
      test::run_shell(SDEM_BINARY " bands --db " + db + " --quantity porosity --kind conformal --format json");
  REQUIRE(ok.code == 0);
  const json bands = json::parse(ok.out);
  for (const json& b : bands["cases"]) {
    CHECK(b["method"] == "split-conformal");
    CHECK(b["training"] == 19);
    CHECK(b["calibration"] == 19);
    for (const json& p : b["points"]) {
      CHECK(p["lower"].get<double>() < p["mean"].get<double>());
      CHECK(p["upper"].get<double>() > p["mean"].get<double>());
    }
  }
  // At 97.5 % it needs 39 calibration curves: undefined, and the warning says how many.
  const test::CliResult more =
      test::run_sdem("bands --db " + db + " --quantity porosity --kind conformal --level 0.975");
  REQUIRE(more.code == 0);
  CHECK_THAT(more.out, Catch::Contains("needs at least 39, about 78 realisations"));
  test::expect_bad_input("plan --db " + db + " --quantity porosity --half-width 0.01 --kind conformal",
                         "must be mean or simultaneous");
}
