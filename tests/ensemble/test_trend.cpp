// sdem trend (issue 36, item 1; docs/STATISTICS.md, "Trends"): the levels are summary's means and
// compare's paired differences; the fit with the replicate as a block is statsmodels' OLS with
// block dummies, and its interval of the slope covers the true slope as often as it says.
#include "ensemble/analysis/trend.hpp"
#include "ensemble/io/random_stream.hpp"
#include "ensemble/stats/trend.hpp"

#include "tests/cli_support.hpp"

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace sdem;
using nlohmann::json;

namespace {

// y = a_r + slope x + curvature x^2 + e at x in `xs`, block effects sd 1, noise sd `noise`.
TrendInput synthetic_trend(RandomStream& rs, const std::vector<double>& xs, int blocks, double slope, double curvature,
                           double noise) {
  TrendInput in;
  in.over = "/x";
  in.level = 0.95;
  std::vector<double> a;
  for (int r = 0; r < blocks; ++r) a.push_back(rs.normal());
  for (std::size_t c = 0; c < xs.size(); ++c) {
    in.parameters[static_cast<int>(c)] = {{"/x", xs[c]}};
    for (int r = 0; r < blocks; ++r)
      in.values[static_cast<int>(c)][r] = a[r] + slope * xs[c] + curvature * xs[c] * xs[c] + noise * rs.normal();
  }
  return in;
}

}  // namespace

TEST_CASE("sdem trend: the levels are summary's means and the differences compare's", "[ensemble][trend][cli][slow]") {
  const std::string dir = test::scratch_dir("trend", "quick");
  std::ifstream in(SDEM_TEST_DATA "/studies/quick.json");
  json doc = json::parse(in);
  doc["realisations"] = 3;
  doc["sweep"] = {{"/roughness/relative", {0.0, 0.005, 0.01}}, {"/material/friction", {0.3, 0.5}}};
  const std::string study = dir + "/study.json", db = dir + "/r.db";
  std::ofstream(study) << doc.dump(2);
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 0);

  const test::CliResult t = test::run_shell(SDEM_BINARY " trend --db " + db +
                                            " --quantity porosity_initial --over /roughness/relative --format json");
  REQUIRE(t.code == 0);
  const json trend = json::parse(t.out);
  const test::CliResult s = test::run_shell(SDEM_BINARY " summary --format json --db " + db + " 2>/dev/null");
  REQUIRE(s.code == 0);
  const json summary = json::parse(s.out);
  // Two groups (friction 0.3 and 0.5), three levels each, ascending, the lowest the baseline.
  REQUIRE(trend["groups"].size() == 2);
  for (const json& g : trend["groups"]) {
    REQUIRE(g["levels"].size() == 3);
    CHECK(g["levels"][0]["value"].get<double>() == 0.0);
    CHECK(g["levels"][2]["value"].get<double>() == 0.01);
    CHECK(g["baseline_case"] == g["levels"][0]["case"]);
    for (const json& l : g["levels"]) {
      const int c = l["case"].get<int>();
      INFO("case " << c);
      const json* sc = nullptr;
      for (const json& x : summary)
        if (x["case"] == c) sc = &x;
      REQUIRE(sc);
      CHECK((*sc)["parameters"]["/material/friction"] == g["parameters"]["/material/friction"]);
      const json& v = (*sc)["scalars"]["porosity_initial"];
      CHECK(l["mean"].get<double>() == v["mean"].get<double>());
      CHECK(l["lower"].get<double>() == v["lower"].get<double>());
      CHECK(l["upper"].get<double>() == v["upper"].get<double>());
      if (!l.contains("difference")) continue;
      std::string args = "compare --quantity porosity_initial --db ";  // appended: GCC 12's -Warray-bounds
      args += db;
      args += " --case " + std::to_string(g["baseline_case"].get<int>());
      args += " " + std::to_string(c);
      const test::CliResult cmp = test::run_sdem(args);
      REQUIRE(cmp.code == 0);
      std::istringstream lines(cmp.out);
      std::string header, row;
      std::getline(lines, header);
      std::getline(lines, row);
      const json& d = l["difference"];
      // compare's CSV row, rebuilt from trend's JSON at compare's precision (csv_number: %.10g).
      auto g10 = [](const json& x) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.10g", x.get<double>());
        return std::string(buf);
      };
      CHECK(row == std::to_string(d["n"].get<int>()) + "," + g10(d["mean"]) + "," + g10(d["sd"]) + "," +
                       g10(d["lower"]) + "," + g10(d["upper"]));
    }
  }
  // A recorded quantity at a grid point of the oedometer stage; --baseline names a case.
  const test::CliResult at =
      test::run_shell(SDEM_BINARY " trend --db " + db +
                      " --quantity axial_stress --over /roughness/relative --at 1:0.004 --baseline 1");
  CHECK(at.code == 0);
  CHECK(at.out.find("group,parameters,value,case") == 0);

  // Refusals, each naming its option and the fix.
  test::expect_bad_input("trend --db " + db + " --quantity porosity_initial --over /roughness/sd", "--over");
  test::expect_bad_input("trend --db " + db + " --quantity axial_stress --over /roughness/relative", "--at STAGE:X");
  test::expect_bad_input("trend --db " + db + " --quantity axial_stress --over /roughness/relative --at 1:0.003",
                         "the nearest point is");
  test::expect_bad_input("trend --db " + db + " --quantity porosity_initial --over /roughness/relative --at 1:0.004",
                         "leave out --at");
  test::expect_bad_input("trend --db " + db + " --quantity porosity_initial --over /roughness/relative --baseline 9",
                         "--baseline");
  test::expect_bad_input("trend --db " + db + " --quantity porosity_initial --over /roughness/relative --fit 1 --log-x",
                         "log10");
}

TEST_CASE("The blocked polynomial fit is statsmodels' OLS with a dummy per replicate", "[stats][trend]") {
  if (test::run_shell("/usr/bin/python3 -c 'import statsmodels' 2>/dev/null").code != 0) {
    test::skip("python3-statsmodels is not installed (scripts/install-deps installs it)");
    return;
  }
  RandomStream rs(11, 0u, 0u, StreamId::other);
  TrendInput in = synthetic_trend(rs, {0.0, 0.5, 1.0, 2.0, 3.5}, 6, 1.5, -0.3, 0.2);
  in.fit_degree = 2;
  const Trend t = compute_trend(in);
  REQUIRE(t.fit.defined);
  const std::string csv = test::scratch_dir("trend", "ols") + "/data.csv";
  {
    std::ofstream out(csv);
    out.precision(17);
    out << "x,y,b\n";
    for (const auto& [c, by_r] : in.values)
      for (const auto& [r, y] : by_r)
        out << in.parameters.at(c).at("/x").get<double>() << ',' << y << ",r" << r << '\n';
  }
  // The band at x = 1.2: the contrast averaging the blocks' intercepts, by statsmodels' t_test.
  const std::string script =
      "import json, warnings; warnings.simplefilter('ignore'); import numpy as np, pandas as pd; "
      "import statsmodels.formula.api as smf; d = pd.read_csv('" +
      csv +
      "'); c = (d.x.min() + d.x.max()) / 2; s = (d.x.max() - d.x.min()) / 2; d['u'] = (d.x - c) / s; "
      "m = smf.ols('y ~ 0 + C(b) + u + I(u**2)', d).fit(); B = d.b.nunique(); u0 = (1.2 - c) / s; "
      "L = np.r_[np.full(B, 1.0 / B), u0, u0 * u0]; tt = m.t_test(L); ci = tt.conf_int(0.05)[0]; "
      "print(json.dumps({'b1': m.params['u'], 'b2': m.params['I(u ** 2)'], 'se1': m.bse['u'], "
      "'se2': m.bse['I(u ** 2)'], 'df': m.df_resid, 'sd': float(np.sqrt(m.scale)), "
      "'fit': float(tt.effect[0]), 'lo': float(ci[0]), 'hi': float(ci[1])}))";
  const test::CliResult r = test::run_shell("/usr/bin/python3 -c \"" + script + "\"");
  INFO(r.out);
  REQUIRE(r.code == 0);
  const json s = json::parse(r.out);
  CHECK(t.fit.coefficients[0] == Approx(s["b1"].get<double>()).epsilon(1e-10));
  CHECK(t.fit.coefficients[1] == Approx(s["b2"].get<double>()).epsilon(1e-10));
  CHECK(t.fit.coefficient_sd[0] == Approx(s["se1"].get<double>()).epsilon(1e-9));
  CHECK(t.fit.coefficient_sd[1] == Approx(s["se2"].get<double>()).epsilon(1e-9));
  CHECK(t.fit.dof == s["df"].get<double>());
  CHECK(t.fit.residual_sd == Approx(s["sd"].get<double>()).epsilon(1e-10));
  // The band's points are evenly spaced over [0, 3.5]: x = 1.2 is not one of them, so evaluate the
  // fit there from the coefficients and the blocks' mean (the point at the centre, u = 0).
  const double u0 = (1.2 - t.fit.centre) / t.fit.scale;
  const TrendFitPoint& mid = t.fit.points.at(kTrendFitPoints / 2);
  REQUIRE(mid.x == Approx(t.fit.centre));
  CHECK(mid.fit + t.fit.coefficients[0] * u0 + t.fit.coefficients[1] * u0 * u0 ==
        Approx(s["fit"].get<double>()).epsilon(1e-10));
  // The ends of the band against statsmodels' interval there (x = 0 and 3.5, u = -1 and 1).
  const std::string ends =
      "import json, warnings; warnings.simplefilter('ignore'); import numpy as np, pandas as pd; "
      "import statsmodels.formula.api as smf; d = pd.read_csv('" +
      csv +
      "'); c = (d.x.min() + d.x.max()) / 2; s = (d.x.max() - d.x.min()) / 2; d['u'] = (d.x - c) / s; "
      "m = smf.ols('y ~ 0 + C(b) + u + I(u**2)', d).fit(); B = d.b.nunique(); "
      "print(json.dumps([list(m.t_test(np.r_[np.full(B, 1.0 / B), u, u * u]).conf_int(0.05)[0]) "
      "for u in (-1.0, 1.0)]))";
  const test::CliResult e = test::run_shell("/usr/bin/python3 -c \"" + ends + "\"");
  REQUIRE(e.code == 0);
  const json band = json::parse(e.out);
  CHECK(t.fit.points.front().lower == Approx(band[0][0].get<double>()).epsilon(1e-9));
  CHECK(t.fit.points.front().upper == Approx(band[0][1].get<double>()).epsilon(1e-9));
  CHECK(t.fit.points.back().lower == Approx(band[1][0].get<double>()).epsilon(1e-9));
  CHECK(t.fit.points.back().upper == Approx(band[1][1].get<double>()).epsilon(1e-9));
}

TEST_CASE("The blocked fit's slope interval covers the true slope at its level", "[stats][trend]") {
  // Block effects (sd 1) far larger than the noise (sd 0.1): without the blocks the interval would
  // be wide; with them it is exact, so its coverage is 0.95 within Monte Carlo error.
  RandomStream rs(5, 0u, 0u, StreamId::other);
  const int trials = 2000;
  int covered = 0;
  for (int k = 0; k < trials; ++k) {
    TrendInput in = synthetic_trend(rs, {0.0, 0.005, 0.01, 0.02}, 5, 2.0, 0.0, 0.01);
    in.fit_degree = 1;
    const Trend t = compute_trend(in);
    REQUIRE(t.fit.defined);
    const double truth = 2.0 * t.fit.scale;  // the slope per unit u
    covered += t.fit.coefficient_lower[0] <= truth && truth <= t.fit.coefficient_upper[0];
  }
  const double p = static_cast<double>(covered) / trials, se = std::sqrt(0.95 * 0.05 / trials);
  INFO("coverage " << p);
  CHECK(std::abs(p - 0.95) < 3.0 * se);
}

TEST_CASE("A trend of a non-numeric or single-valued parameter refuses a fit and names why", "[stats][trend]") {
  TrendInput in;
  in.over = "/contact/normal";
  in.parameters = {{0, {{"/contact/normal", "hertz"}}}, {1, {{"/contact/normal", "rough-gw"}}}};
  in.values = {{0, {{0, 1.0}, {1, 2.0}}}, {1, {{0, 1.5}, {1, 2.5}}}};
  const Trend levels = compute_trend(in);  // levels need no number
  REQUIRE(levels.groups.size() == 1);
  CHECK(levels.groups[0].levels[1].difference.mean == Approx(0.5));
  in.fit_degree = 1;
  CHECK_THROWS_WITH(compute_trend(in), Catch::Contains("not a number"));
  in.over = "/x";
  in.parameters = {{0, {{"/x", 1.0}}}, {1, {{"/x", 1.0}}}};
  const Trend one = compute_trend(in);
  CHECK_FALSE(one.fit.defined);
  CHECK_THAT(one.fit.why, Catch::Contains("distinct values"));
  in.over = "/y";
  CHECK_THROWS_WITH(compute_trend(in), Catch::Contains("its parameters: /x"));
}
