// Designs beyond grids (issue 35, item 4; docs/STUDY.md, "design"): unscrambled Sobol' and Halton
// points against an independent implementation (scipy.stats.qmc, Debian's python3-scipy), the
// scrambled Sobol' points and the Latin hypercube by their properties (nets, one point per
// stratum), and a design study that runs, resumes after a kill, shards, merges and grows.
#include "ensemble/study/design.hpp"
#include "ensemble/study/growth.hpp"
#include "ensemble/study/reader.hpp"

#include "tests/cli_support.hpp"
#include "tests/db_support.hpp"

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <unistd.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

using namespace sdem;
using nlohmann::json;

namespace {

namespace fs = std::filesystem;

std::string design_dir(const std::string& test) { return test::scratch_dir("design", test); }

// scipy.stats.qmc's points (unscrambled), or nothing when scipy is not installed.
bool have_scipy() { return test::run_shell("/usr/bin/python3 -c 'import scipy.stats.qmc' 2>/dev/null").code == 0; }

std::vector<double> scipy_points(const std::string& engine, int n, int d) {
  const std::string script =
      "import json, warnings; warnings.simplefilter('ignore'); from scipy.stats import qmc; "
      "print(json.dumps(qmc." +
      engine + "(" + std::to_string(d) + ", scramble=False).random(" + std::to_string(n) + ").ravel().tolist()))";
  const test::CliResult r = test::run_shell("/usr/bin/python3 -c \"" + script + "\"");
  REQUIRE(r.code == 0);
  return json::parse(r.out).get<std::vector<double>>();
}

// Each elementary interval of volume 2^-m, [a 2^-k, (a+1) 2^-k) x [b 2^-(m-k), (b+1) 2^-(m-k)),
// holds exactly one of the first 2^m points in dimensions (i, j): a (0, m, 2)-net.
bool is_net(const std::vector<double>& x, int d, int i, int j, int m) {
  const int n = 1 << m;
  for (int k = 0; k <= m; ++k) {
    std::vector<int> count(static_cast<std::size_t>(n), 0);
    for (int p = 0; p < n; ++p) {
      const int a = static_cast<int>(x[static_cast<std::size_t>(p) * d + i] * (1 << k));
      const int b = static_cast<int>(x[static_cast<std::size_t>(p) * d + j] * (1 << (m - k)));
      ++count[static_cast<std::size_t>(a * (1 << (m - k)) + b)];
    }
    for (int c : count)
      if (c != 1) return false;
  }
  return true;
}

json quick_design(const json& design) {
  std::ifstream in(SDEM_TEST_DATA "/studies/quick.json");
  json doc = json::parse(in);
  doc["sweep"] = json::object();
  doc["design"] = design;
  return doc;
}

std::string write(const std::string& dir, const std::string& name, const json& doc) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << doc.dump(2);
  return path;
}

const json kSobol16 = {
    {"kind", "sobol"},
    {"points", 16},
    {"ranges", {{"/roughness/relative", {0.0, 0.01}}, {"/contact/mu", {{"range", {1.0, 50.0}}, {"scale", "log"}}}}}};

}  // namespace

TEST_CASE("Unscrambled Sobol' and Halton points are scipy.stats.qmc's, point for point", "[design]") {
  if (!have_scipy()) {
    test::skip("python3-scipy is not installed (scripts/install-deps installs it)");
    return;
  }
  for (const int n : {64, 37}) {
    INFO("n " << n);
    const std::vector<double> ours = sobol_points(n, kMaxSobolDimensions, false, 1);
    const std::vector<double> theirs = scipy_points("Sobol", n, kMaxSobolDimensions);
    REQUIRE(ours.size() == theirs.size());
    for (std::size_t k = 0; k < ours.size(); ++k) {
      INFO("point " << k / kMaxSobolDimensions << " dimension " << k % kMaxSobolDimensions);
      REQUIRE(ours[k] == theirs[k]);  // dyadic rationals: exact
    }
    const std::vector<double> h = halton_points(n, 10), hs = scipy_points("Halton", n, 10);
    REQUIRE(h.size() == hs.size());
    for (std::size_t k = 0; k < h.size(); ++k) REQUIRE(h[k] == Approx(hs[k]).margin(1e-15));
  }
}

TEST_CASE("Sobol' prefixes are nets, scrambled or not, and a Latin hypercube has one point per stratum", "[design]") {
  for (const bool scramble : {false, true}) {
    INFO((scramble ? "scrambled" : "unscrambled"));
    const int d = kMaxSobolDimensions;
    const std::vector<double> x = sobol_points(1024, d, scramble, 42);
    for (int m = 1; m <= 10; ++m) {
      INFO("m " << m);
      CHECK(is_net(x, d, 0, 1, m));  // the first two dimensions: t = 0
      for (int j = 0; j < d; ++j) {  // each dimension alone: one point in each interval of 2^-m
        std::set<int> cells;
        for (int p = 0; p < (1 << m); ++p)
          cells.insert(static_cast<int>(x[static_cast<std::size_t>(p) * d + j] * (1 << m)));
        CHECK(cells.size() == static_cast<std::size_t>(1 << m));
      }
    }
  }
  // The scramble is deterministic from the seed and moves the points.
  CHECK(sobol_points(8, 3, true, 5) == sobol_points(8, 3, true, 5));
  CHECK(sobol_points(8, 3, true, 5) != sobol_points(8, 3, true, 6));
  CHECK(sobol_points(8, 3, true, 5) != sobol_points(8, 3, false, 5));
  for (const int n : {1, 7, 37}) {
    const int d = 5;
    const std::vector<double> x = latin_hypercube_points(n, d, 11);
    for (int j = 0; j < d; ++j) {
      std::set<int> strata;
      for (int p = 0; p < n; ++p) {
        const double v = x[static_cast<std::size_t>(p) * d + j];
        CHECK(v >= 0.0);
        CHECK(v < 1.0);
        strata.insert(static_cast<int>(v * n));
      }
      CHECK(strata.size() == static_cast<std::size_t>(n));
    }
  }
  CHECK(latin_hypercube_points(37, 5, 11) != latin_hypercube_points(37, 5, 12));
}

TEST_CASE("A design's points map onto their ranges and go into each case of the sweep", "[design][study]") {
  json doc = quick_design(kSobol16);
  doc["sweep"] = {{"/material/friction", {0.3, 0.5}}};
  std::vector<StudyCase> cases;
  const StudySpec spec = read_study_text(doc.dump(), "design", &cases);
  REQUIRE(cases.size() == 32);
  const std::vector<double> unit = sobol_points(16, 2, false, spec.seed);
  for (int c = 0; c < 32; ++c) {
    INFO("case " << c);
    const int p = c % 16;  // the point varies fastest
    CHECK(cases[c].parameters.at("/material/friction") == (c < 16 ? 0.3 : 0.5));
    // The ranges in the order of their pointers: /contact/mu first, on a log scale.
    CHECK(cases[c].parameters.at("/contact/mu").get<double>() ==
          Approx(std::exp(std::log(50.0) * unit[static_cast<std::size_t>(p) * 2])));
    CHECK(cases[c].parameters.at("/roughness/relative").get<double>() ==
          Approx(0.01 * unit[static_cast<std::size_t>(p) * 2 + 1]));
    CHECK(cases[c].spec.roughness.relative == cases[c].parameters.at("/roughness/relative").get<double>());
  }
  // The normalised study reads back to itself.
  CHECK(to_json(read_study_text(to_json(spec).dump(), "again")).dump() == to_json(spec).dump());
  // A table of points.
  json table = quick_design({{"points", {{{"/contact/mu", 5}}, {{"/contact/mu", 20}}, {{"/contact/mu", 40}}}}});
  read_study_text(table.dump(), "table", &cases);
  REQUIRE(cases.size() == 3);
  CHECK(cases[1].spec.law.index() == spec.law.index());
  CHECK(cases[2].parameters.dump() == R"({"/contact/mu":40})");
}

TEST_CASE("Bad designs are refused with their pointers", "[design][study][input]") {
  auto errors_of = [](const json& design, const json& sweep = json::object()) {
    json doc = quick_design(design);
    doc["sweep"] = sweep;
    try {
      read_study_text(doc.dump(), "bad");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(
      errors_of({{"kind", "sobol"}, {"points", 8}, {"ranges", {{"/contact/mu", {5, 1}}}}}),
      Catch::Contains("/design/ranges/~1contact~1mu: must give a range [low, high] of two numbers with low < high"));
  CHECK_THAT(
      errors_of(
          {{"kind", "sobol"}, {"points", 8}, {"ranges", {{"/contact/mu", {{"range", {0, 1}}, {"scale", "log"}}}}}}),
      Catch::Contains("a log scale needs low > 0"));
  CHECK_THAT(errors_of({{"kind", "sobolx"}, {"points", 8}, {"ranges", {{"/contact/mu", {1, 5}}}}}),
             Catch::Contains("/design/kind"));
  CHECK_THAT(errors_of({{"kind", "halton"}, {"points", 8}, {"scramble", true}, {"ranges", {{"/contact/mu", {1, 5}}}}}),
             Catch::Contains("/design/scramble: only a Sobol' design is scrambled"));
  CHECK_THAT(errors_of({{"kind", "sobol"}, {"points", 0}, {"ranges", {{"/contact/mu", {1, 5}}}}}),
             Catch::Contains("/design/points: must be a whole number of points"));
  CHECK_THAT(
      errors_of({{"kind", "sobol"}, {"points", 8}, {"ranges", {{"/contact/mu", {1, 5}}}}}, {{"/contact/mu", {1, 2}}}),
      Catch::Contains("\"/contact/mu\" is swept too"));
  CHECK_THAT(errors_of({{"kind", "sobol"}, {"points", 8}, {"ranges", {{"/seed", {1, 5}}}}}),
             Catch::Contains("cannot vary between cases"));
  CHECK_THAT(errors_of({{"kind", "sobol"}, {"points", 8}, {"ranges", {{"/contact/muu", {1, 5}}}}}),
             Catch::Contains("/design: \"/contact/muu\" names no key of the study"));
  CHECK_THAT(errors_of({{"points", {{{"/contact/mu", 5}}, {{"/roughness/relative", 0.001}}}}}),
             Catch::Contains("/design/points/1: gives other keys than point 0"));
  CHECK_THAT(errors_of({{"points", {{{"/contact/mu", -5}}}}}), Catch::Contains("/contact/mu"));
  json many = json::object();
  for (int k = 0; k < 22; ++k) many["/stages/0/pressure" + std::string(k, 'x')] = {1, 2};
  CHECK_THAT(errors_of({{"kind", "sobol"}, {"points", 8}, {"ranges", many}}),
             Catch::Contains("a sobol design takes at most 21"));
}

TEST_CASE("A 16-point Sobol' design runs, resumes after a kill, shards and merges into one run's tables",
          "[design][reliability][slow]") {
  const std::string dir = design_dir("run");
  const std::string study = write(dir, "sobol.json", quick_design(kSobol16));
  const std::string single = dir + "/single.db", killed = dir + "/killed.db", merged = dir + "/merged.db";
  REQUIRE(test::run_sdem("run " + study + " --db " + single + " --threads 2 --quiet").code == 0);
  CHECK(test::table_rows(single).size() > 16);
  // Killed in the middle of its 5th realisation's transaction, then resumed.
  CHECK(test::run_shell("SDEM_TEST_CRASH_IN_WRITE=5 " SDEM_BINARY " run " + study + " --db " + killed +
                        " --quiet >/dev/null 2>&1")
            .code == 9);
  const test::CliResult resumed = test::run_sdem("run " + study + " --db " + killed);
  CHECK_THAT(resumed.out, Catch::Contains("12 done, 0 failed, 4 already there"));
  CHECK(test::table_rows(killed) == test::table_rows(single));
  std::string shards;
  for (int k = 0; k < 3; ++k) {
    const std::string shard = dir + "/s" + std::to_string(k) + ".db";
    REQUIRE(test::run_sdem("run " + study + " --db " + shard + " --shard " + std::to_string(k) + "/3 --quiet").code ==
            0);
    shards += " " + shard;
  }
  REQUIRE(test::run_sdem("merge " + merged + shards).code == 0);
  CHECK(test::table_rows(merged) == test::table_rows(single));
}

TEST_CASE("Sobol' and Halton designs and tables grow by points but a Latin hypercube cannot",
          "[design][growth][slow]") {
  const std::string dir = design_dir("growth");
  for (const std::string kind : {"sobol", "halton"}) {
    INFO(kind);
    json small = kSobol16;
    small["kind"] = kind;
    small["points"] = 8;
    const std::string db = dir + "/" + kind + ".db", fresh = dir + "/" + kind + "-fresh.db";
    REQUIRE(
        test::run_sdem("run " + write(dir, kind + "8.json", quick_design(small)) + " --db " + db + " --quiet").code ==
        0);
    json large = small;
    large["points"] = 16;
    const std::string file = write(dir, kind + "16.json", quick_design(large));
    const test::CliResult r = test::run_sdem("run " + file + " --db " + db);
    CHECK_THAT(r.out, Catch::Contains("the study grew (design 8 -> 16 points)"));
    CHECK_THAT(r.out, Catch::Contains("8 done, 0 failed, 8 already there"));
    REQUIRE(test::run_sdem("run " + file + " --db " + fresh + " --quiet").code == 0);
    CHECK(test::table_rows(db) == test::table_rows(fresh));  // appended points: the same indices
    test::expect_bad_input("run " + write(dir, kind + "4.json", quick_design(small)) + " --db " + db,
                           "/design/points: the database holds this design with 16 points and the file gives 8");
  }
  json lhs = kSobol16;
  lhs["kind"] = "latin-hypercube";
  lhs["points"] = 8;
  const std::string db = dir + "/lhs.db";
  REQUIRE(test::run_sdem("run " + write(dir, "lhs8.json", quick_design(lhs)) + " --db " + db + " --quiet").code == 0);
  lhs["points"] = 16;
  test::expect_bad_input("run " + write(dir, "lhs16.json", quick_design(lhs)) + " --db " + db,
                         "a Latin hypercube of 16 points shares no point with the one of 8");
  // A table grows by points appended; a changed point is another study.
  const json t2 = {{"points", {{{"/contact/mu", 5}}, {{"/contact/mu", 20}}}}};
  const json t3 = {{"points", {{{"/contact/mu", 5}}, {{"/contact/mu", 20}}, {{"/contact/mu", 40}}}}};
  const json t2b = {{"points", {{{"/contact/mu", 5}}, {{"/contact/mu", 25}}, {{"/contact/mu", 40}}}}};
  const std::string tdb = dir + "/table.db";
  REQUIRE(test::run_sdem("run " + write(dir, "t2.json", quick_design(t2)) + " --db " + tdb + " --quiet").code == 0);
  CHECK_THAT(test::run_sdem("run " + write(dir, "t3.json", quick_design(t3)) + " --db " + tdb).out,
             Catch::Contains("1 done, 0 failed, 2 already there"));
  test::expect_bad_input("run " + write(dir, "t2b.json", quick_design(t2b)) + " --db " + tdb,
                         "/design/points: the first 3 points differ from the stored design's");
}
