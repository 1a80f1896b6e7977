// Variance components of a nested replication (issue 35, item 3; docs/STATISTICS.md, "Variance
// components"): on synthetic data with known components the intervals cover as stated; the mean
// squares and the estimates agree with an independent implementation (statsmodels: the ANOVA
// table of an OLS fit, and the REML fit of a linear mixed model, which for a balanced one-way
// design equals the ANOVA estimate when that is positive); a deterministic draw gives exactly 0.
#include "ensemble/io/random_stream.hpp"
#include "ensemble/stats/components.hpp"

#include "tests/cli_support.hpp"
#include "tests/db_support.hpp"

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace sdem;

namespace {

std::vector<std::vector<double>> draw_nested(RandomStream& rs, int packings, int draws, double sd_between,
                                             double sd_within) {
  std::vector<std::vector<double>> y(packings, std::vector<double>(draws));
  for (auto& p : y) {
    const double a = sd_between * rs.normal();
    for (double& v : p) v = 0.4 + a + sd_within * rs.normal();
  }
  return y;
}

}  // namespace

TEST_CASE("Nested variance components cover their true values as stated", "[stats][components]") {
  const int reps = 3000;
  for (const int packings : {4, 10}) {
    for (const double ratio : {0.25, 1.0, 4.0}) {  // sigma_b^2 / sigma_w^2
      const int draws = 3;
      const double sw = 0.01, sb = sw * std::sqrt(ratio);
      RandomStream rs(99, static_cast<std::uint32_t>(packings), static_cast<std::uint32_t>(ratio * 100),
                      StreamId::other);
      int within = 0, between = 0;
      for (int k = 0; k < reps; ++k) {
        const VarianceComponents c = nested_components(draw_nested(rs, packings, draws, sb, sw));
        REQUIRE(c.defined);
        within += c.within_lower <= sw * sw && sw * sw <= c.within_upper;
        between += c.between_lower <= sb * sb && sb * sb <= c.between_upper;
      }
      const double se = std::sqrt(0.95 * 0.05 / reps);
      INFO("P " << packings << " R " << draws << " ratio " << ratio << ": within " << double(within) / reps
                << ", between " << double(between) / reps);
      CHECK(std::abs(double(within) / reps - 0.95) < 3 * se);  // exact (chi-square)
      // The modified large-sample interval is approximate and errs on the safe side (Burdick &
      // Graybill 1992 report 0.94-0.97 over such designs).
      CHECK(double(between) / reps > 0.95 - 3 * se);
      CHECK(double(between) / reps < 0.985);
    }
  }
}

TEST_CASE("A deterministic draw has a within-packing component of exactly zero", "[stats][components]") {
  const std::vector<std::vector<double>> y = {{0.41, 0.41, 0.41}, {0.39, 0.39, 0.39}, {0.43, 0.43, 0.43}};
  const VarianceComponents c = nested_components(y);
  CHECK(c.within_zero);
  CHECK(c.within == 0.0);
  CHECK(c.within_lower == 0.0);
  CHECK(c.within_upper == 0.0);
  CHECK(c.between == Approx(0.0004));  // the packing means' variance
  CHECK(c.between_lower > 0.0);
  CHECK(c.between_share() == 1.0);
  // Negative estimates are reported as 0, with the raw value kept.
  const VarianceComponents n = nested_components({{0.0, 1.0}, {1.0, 0.0}, {0.5, 0.5}});
  CHECK(n.between_raw < 0.0);
  CHECK(n.between_truncated);
  CHECK(n.between == 0.0);
  // A packing with a draw missing is left out.
  const VarianceComponents d = nested_components({{0.1, 0.2}, {0.3, std::nan("")}, {0.5, 0.4}});
  CHECK(d.packings == 2);
  CHECK(d.dropped == 1);
}

TEST_CASE("Variance components agree with statsmodels' ANOVA table and REML fit", "[stats][components]") {
  if (test::run_shell("/usr/bin/python3 -c 'import statsmodels' 2>/dev/null").code != 0) {
    test::skip("python3-statsmodels is not installed (scripts/install-deps installs it)");
    return;
  }
  RandomStream rs(7, 0u, 0u, StreamId::other);
  const std::vector<std::vector<double>> y = draw_nested(rs, 8, 4, 0.02, 0.01);
  const VarianceComponents c = nested_components(y);
  REQUIRE(!c.between_truncated);
  const std::string csv =
      (std::filesystem::temp_directory_path() / ("sdem_components_" + std::to_string(::getpid()) + ".csv")).string();
  {
    std::ofstream out(csv);
    out.precision(17);
    out << "packing,y\n";
    for (std::size_t p = 0; p < y.size(); ++p)
      for (double v : y[p]) out << "p" << p << "," << v << "\n";
  }
  const std::string script =
      "import json, warnings; warnings.simplefilter('ignore'); import pandas as pd; "
      "import statsmodels.formula.api as smf; from statsmodels.stats.anova import anova_lm; "
      "d = pd.read_csv('" +
      csv +
      "'); a = anova_lm(smf.ols('y ~ C(packing)', d).fit()); "
      "m = smf.mixedlm('y ~ 1', d, groups=d['packing']).fit(reml=True); "
      "print(json.dumps({'ms_b': a['mean_sq'].iloc[0], 'ms_w': a['mean_sq'].iloc[1], "
      "'between': float(m.cov_re.iloc[0, 0]), 'within': float(m.scale)}))";
  const test::CliResult r = test::run_shell("/usr/bin/python3 -c \"" + script + "\"");
  std::filesystem::remove(csv);
  INFO(r.out);
  REQUIRE(r.code == 0);
  const nlohmann::json s = nlohmann::json::parse(r.out);
  CHECK(c.ms_between == Approx(s["ms_b"].get<double>()).epsilon(1e-10));
  CHECK(c.ms_within == Approx(s["ms_w"].get<double>()).epsilon(1e-10));
  CHECK(c.between == Approx(s["between"].get<double>()).epsilon(1e-4));
  CHECK(c.within == Approx(s["within"].get<double>()).epsilon(1e-4));
}

namespace {

std::string replication_study(const std::string& name, const nlohmann::json& replication, double cv = -1.0) {
  std::ifstream in(SDEM_TEST_DATA "/studies/quick.json");
  nlohmann::json doc = nlohmann::json::parse(in);
  doc.erase("realisations");
  doc["roughness"] = {{"relative", 0.01}};
  doc["sweep"] = cv < 0.0 ? nlohmann::json{{"/roughness/cv", {0.0, 0.3}}} : nlohmann::json::object();
  if (cv >= 0.0) doc["roughness"]["cv"] = cv;
  if (!replication.is_null()) doc["replication"] = replication;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("sdem_rep_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << doc.dump(2);
  return path;
}

}  // namespace

TEST_CASE("A study of 4 packings x 3 roughness draws reports both components, the roughness one 0 at cv 0",
          "[components][ensemble]") {
  const std::string study = replication_study("rep.json", {{"packings", 4}, {"roughness_draws", 3}});
  const std::string db = study + ".db";
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --new --threads 2 --quiet").code == 0);
  const test::CliResult r = test::run_shell(SDEM_BINARY " summary --format json --db " + db);
  REQUIRE(r.code == 0);
  const nlohmann::json cases = nlohmann::json::parse(r.out);
  REQUIRE(cases.size() == 2);
  for (const nlohmann::json& c : cases) {
    const bool smooth_factors = c["parameters"]["/roughness/cv"] == 0.0;
    INFO("cv " << c["parameters"].dump());
    CHECK(c["done"] == 12);
    int nonzero_within = 0;
    for (const auto& [name, comp] : c["components"].items()) {
      INFO(name);
      CHECK(comp["packings"] == 4);
      CHECK(comp["draws"] == 3);
      if (smooth_factors) {  // every draw of a packing is the same run
        CHECK(comp["within"]["exactly_zero"] == true);
        CHECK(comp["within"]["estimate"] == 0.0);
        CHECK(comp["within"]["upper"] == 0.0);
      }
      if (comp["within"]["estimate"].is_number() && comp["within"]["estimate"].get<double>() > 0.0) ++nonzero_within;
      CHECK(comp["between"]["lower"].get<double>() <= comp["between"]["estimate"].get<double>());
      CHECK(comp["between"]["estimate"].get<double>() <= comp["between"]["upper"].get<double>());
    }
    if (!smooth_factors) {
      CHECK(nonzero_within > 5);  // the roughness factors move the case shares, coordination, porosity
      const nlohmann::json& p = c["components"]["case_I_share_initial"]["within"];
      CHECK(p["lower"].get<double>() > 0.0);
    }
    CHECK(c["curve_components"]["porosity"].size() >= 3);  // one per grid point
  }
  const test::CliResult table = test::run_sdem("summary --db " + db);
  CHECK_THAT(table.out, Catch::Contains("variance components, 4 packings x 3 roughness draws"));
  CHECK_THAT(table.out, Catch::Contains("exactly 0: every draw the same"));
}

TEST_CASE("Replication with one draw per packing is the plain study, and combines with counts as stated",
          "[components][ensemble]") {
  // Packing p, draw 0 draws the streams of replicate p: the same results as realisations = P.
  const std::string nested = replication_study("one.json", {{"packings", 3}, {"roughness_draws", 1}}, 0.3);
  const std::string plain = replication_study("plain.json", nullptr, 0.3);
  {
    std::ifstream in(plain);
    nlohmann::json doc = nlohmann::json::parse(in);
    doc["realisations"] = 3;
    std::ofstream(plain) << doc.dump(2);
  }
  REQUIRE(test::run_sdem("run " + nested + " --db " + nested + ".db --new --quiet").code == 0);
  REQUIRE(test::run_sdem("run " + plain + " --db " + plain + ".db --new --quiet").code == 0);
  const auto rows = [](const std::string& db) {
    std::string out;
    for (const std::string& row : test::table_rows(db)) out += row + "\n";
    return out;
  };
  CHECK(rows(nested + ".db") == rows(plain + ".db"));
  CHECK(rows(nested + ".db").size() > 100);
  // Refused: a realisations that is not P x R, and a stopping rule.
  const std::string bad = replication_study("bad.json", {{"packings", 3}, {"roughness_draws", 2}}, 0.3);
  {
    std::ifstream in(bad);
    nlohmann::json doc = nlohmann::json::parse(in);
    doc["realisations"] = 5;
    std::ofstream(bad) << doc.dump(2);
  }
  test::expect_bad_input("validate " + bad,
                         "/realisations: with /replication the realisations of a case are "
                         "packings x roughness_draws (6)");
  // Growth: more packings run only the new ones; more draws per packing are another study.
  const std::string grown = replication_study("grown.json", {{"packings", 4}, {"roughness_draws", 1}}, 0.3);
  const test::CliResult g = test::run_sdem("run " + grown + " --db " + nested + ".db");
  CHECK_THAT(g.out, Catch::Contains("realisations 3 -> 4; replication/packings 3 -> 4"));
  CHECK_THAT(g.out, Catch::Contains("1 done, 0 failed, 3 already there"));
  const std::string draws = replication_study("draws.json", {{"packings", 4}, {"roughness_draws", 2}}, 0.3);
  test::expect_bad_input("run " + draws + " --db " + nested + ".db", "differs at /replication/roughness_draws");
}
