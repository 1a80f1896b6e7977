// Bands, comparisons, summaries and plots of real (small) runs, checked against the raw stored
// values and against independent computations: stages keyed and cumulative, n = 1 undefined,
// failures counted, long parameters surviving CSV and JSON (parsed back by a CSV reader written
// here), refusals with exit 2, version-1 databases refused, the stopping rule deterministic for
// any thread count and after a kill, and sdem plan against a direct search.
#include "ensemble/analysis/analysis.hpp"
#include "ensemble/report/band_plot.hpp"
#include "ensemble/report/names.hpp"
#include "ensemble/stats/bands.hpp"
#include "ensemble/stats/stats.hpp"
#include "ensemble/store/store.hpp"

#include "tests/cli_support.hpp"

#include <catch2/catch.hpp>

#include <boost/math/distributions/students_t.hpp>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

using namespace sdem;
using nlohmann::json;

namespace {

std::string bands_temp(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("sdem_bands_" + std::to_string(::getpid()) + "_" + name);
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + s);
  return p.string();
}

json tiny() {
  std::ifstream in(std::string(SDEM_TEST_DATA "/studies/tiny.json"));
  return json::parse(in);
}

std::string write_study(const json& doc, const std::string& name) {
  const std::string path = bands_temp(name + ".json");
  std::ofstream(path) << doc.dump(2);
  return path;
}

struct Split {
  int code;
  std::string out, err;
};

// Runs sdem with stdout and stderr kept apart.
Split run_split(const std::string& args) {
  // Per process and call: tests run in parallel.
  static int calls = 0;
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(++calls);
  const std::string out = bands_temp("stdout_" + tag + ".txt"), err = bands_temp("stderr_" + tag + ".txt");
  const int status = std::system((std::string(SDEM_BINARY " ") + args + " > " + out + " 2> " + err).c_str());
  std::stringstream o, e;
  o << std::ifstream(out).rdbuf();
  e << std::ifstream(err).rdbuf();
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, o.str(), e.str()};
}

// RFC 4180 reader, independent of the writer: rows of fields.
std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, any = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"')
        field += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        field += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      row.push_back(field), field.clear();
    } else if (c == '\n') {
      row.push_back(field), field.clear();
      rows.push_back(row), row.clear();
      any = false;
      continue;
    } else {
      field += c;
    }
    any = true;
  }
  if (any) row.push_back(field), rows.push_back(row);
  return rows;
}

}  // namespace

TEST_CASE("Two loading stages: records keyed by stage, strain cumulative, no zig-zag", "[ensemble][stats][stages]") {
  json doc = tiny();
  doc["stages"] = json::parse(R"([{"type": "isotropic", "pressure": 1e5},
      {"type": "oedometer", "final_strain": 0.01, "record_every": 0.005},
      {"type": "oedometer", "final_strain": 0.02, "record_every": 0.005}])");
  doc["sweep"] = json::object();
  const std::string study = write_study(doc, "two_stages"), db = bands_temp("two_stages.db");
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 0);
  auto h = open_results(db);
  // The actual axial strain (from the wall positions, an independent measure) follows the
  // cumulative grid across the stage change.
  sql::Statement q(
      *h,
      "SELECT stage, x, value FROM records WHERE quantity = 'axial_strain' AND replicate = 0 ORDER BY record_index");
  std::vector<std::tuple<int, double, double>> rec;
  while (q.step()) rec.emplace_back(static_cast<int>(q.column_int(0)), q.column_double(1), q.column_double(2));
  REQUIRE(rec.size() == 5);
  const int stages[5] = {0, 1, 1, 2, 2};
  const double xs[5] = {0.0, 0.005, 0.01, 0.015, 0.02};
  for (int i = 0; i < 5; ++i) {
    CHECK(std::get<0>(rec[i]) == stages[i]);
    CHECK(std::get<1>(rec[i]) == Approx(xs[i]).margin(1e-12));
    CHECK(std::get<2>(rec[i]) == Approx(xs[i]).margin(2e-4));
  }
  // bands: per case the x grid increases through the stages.
  const Split b = run_split("bands --db " + db + " --quantity porosity");
  REQUIRE(b.code == 0);
  const auto rows = parse_csv(b.out);
  REQUIRE(rows.size() == 6);
  CHECK(rows[0] == std::vector<std::string>{"case", "stage", "x", "n", "mean", "sd", "lower", "upper", "clipped"});
  for (std::size_t i = 2; i < rows.size(); ++i) CHECK(std::stod(rows[i][2]) > std::stod(rows[i - 1][2]));
  const Split one = run_split("bands --db " + db + " --quantity porosity --stage 2 --format json");
  REQUIRE(one.code == 0);
  const json j = json::parse(one.out);
  REQUIRE(j["cases"].size() == 1);
  CHECK(j["cases"][0]["stage"] == 2);
  CHECK(j["cases"][0]["points"].size() == 2);
  test::expect_bad_input("bands --db " + db + " --quantity porosity --stage 3", "--stage: must be in [0, 2]");
  // A later leg must move (cumulative final_strain; below the previous one it unloads).
  doc["stages"][2]["final_strain"] = 0.01;
  test::expect_bad_input("validate " + write_study(doc, "not_beyond"),
                         "/stages/2/final_strain: equals 0.01, where the loading leg before it ends");
}

TEST_CASE("Simultaneous bands lie between the pointwise and the Bonferroni band", "[ensemble][stats][slow]") {
  const std::string db = bands_temp("sim.db");
  REQUIRE(test::run_sdem("run " + std::string(SDEM_SOURCE_DIR "/studies/smoke.json --db ") + db + " --quiet").code ==
          0);
  for (const std::string quantity : {"porosity", "axial_stress", "case_III_share"}) {
    const Split s = run_split("bands --db " + db + " --quantity " + quantity + " --kind simultaneous --format json");
    REQUIRE(s.code == 0);
    const json doc = json::parse(s.out);  // kept: a loop over a temporary's member dangles
    CHECK(doc["cases"].size() >= 2);      // the smoke study's two cases, each with its stages
    for (const auto& block : doc["cases"]) {
      const int n = block["points"][0]["n"];
      const int m = static_cast<int>(block["points"].size());
      const boost::math::students_t_distribution<double> t(n - 1.0);
      const double pointwise = boost::math::quantile(t, 0.975), bonferroni = boost::math::quantile(t, 1.0 - 0.025 / m);
      INFO(quantity << " case " << block["case"] << " stage " << block["stage"] << " method " << block["method"]);
      const double c = block["critical_value"];
      CHECK(c >= pointwise * (1 - 1e-9));
      CHECK(c <= bonferroni * (1 + 1e-9));
      for (const auto& p : block["points"]) {
        if (p["sd"].get<double>() == 0.0) continue;
        const double half = 0.5 * (p["upper"].get<double>() - p["lower"].get<double>());
        CHECK(half == Approx(c * p["sd"].get<double>() / std::sqrt(static_cast<double>(n))).epsilon(1e-9));
        CHECK(std::abs(half) < 1e6 * std::abs(p["mean"].get<double>()) + 1e-300);  // no runaway band
      }
    }
  }
}

TEST_CASE("One realisation: intervals undefined, never zero-width", "[ensemble][stats]") {
  json doc = tiny();
  doc["realisations"] = 1;
  const std::string study = write_study(doc, "single"), db = bands_temp("single.db");
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 0);
  const Split csv = run_split("bands --db " + db + " --quantity porosity");
  REQUIRE(csv.code == 0);
  CHECK_THAT(csv.err, Catch::Contains("one realisation only: intervals are undefined"));
  // One row per case, stage and grid point the database holds porosity at (counted by SQL).
  std::int64_t points = 0;
  {
    auto h = open_results(db);
    sql::Statement q(*h,
                     "SELECT COUNT(*) FROM (SELECT DISTINCT case_index, stage, x FROM records "
                     "WHERE quantity = 'porosity')");
    REQUIRE(q.step());
    points = q.column_int(0);
  }
  REQUIRE(points >= 4);
  int rows = 0;
  for (const auto& row : parse_csv(csv.out)) {
    REQUIRE(row.size() == 9);
    if (row[0] == "case") continue;
    ++rows;
    CHECK(row[3] == "1");
    CHECK(row[5].empty());
    CHECK(row[6].empty());
    CHECK(row[7].empty());
  }
  CHECK(rows == points);
  const Split js = run_split("bands --db " + db + " --quantity porosity --kind simultaneous --format json");
  REQUIRE(js.code == 0);
  const json bands = json::parse(js.out);
  int json_points = 0;
  for (const auto& block : bands["cases"]) {
    CHECK(block["critical_value"].is_null());
    for (const auto& p : block["points"]) {
      CHECK((p["lower"].is_null() && p["upper"].is_null() && p["sd"].is_null()));
      ++json_points;
    }
  }
  CHECK(json_points == points);
  const Split sum = run_split("summary --db " + db + " --format json");
  REQUIRE(sum.code == 0);
  CHECK_THAT(sum.err, Catch::Contains("one realisation: intervals are undefined"));
  CHECK(json::parse(sum.out)[0]["scalars"]["porosity_initial"]["lower"].is_null());
}

TEST_CASE("Failed realisations are counted in bands, summary and plot, and labels follow the case",
          "[ensemble][stats][failure]") {
  json doc = tiny();
  // Case 0 cannot reach equilibrium in 100 steps: all its realisations fail; case 1 runs.
  doc["sweep"] = json::parse(R"({"/stages/0/max_steps": [100, 2000000]})");
  const std::string study = write_study(doc, "half_failed"), db = bands_temp("half_failed.db");
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 1);
  const Split b = run_split("bands --db " + db + " --quantity porosity --format json");
  REQUIRE(b.code == 0);
  CHECK_THAT(b.err, Catch::Contains("case 0: 2 of 2 realisation(s) failed"));
  const json j = json::parse(b.out);
  REQUIRE(j["cases"].size() == 2);  // case 1, stages 0 and 1
  for (const auto& block : j["cases"]) {
    CHECK(block["case"] == 1);
    CHECK(block["failed"] == 0);
  }
  const Split s = run_split("summary --db " + db);
  CHECK_THAT(s.err, Catch::Contains("case 0: 2 realisation(s) failed"));
  CHECK_THAT(s.out, Catch::Contains("failed: replicate 1: isotropic: not in equilibrium after 100 steps"));
  // The plot's only curve is case 1's, and says so.
  const BandSet bands = compute_bands(db, "porosity", 0.95, BandKind::mean);
  const std::string script = band_plot_script(bands, "d.dat", "p.png", json::object());
  // Named by its parameter, in the second case's colour (as in every figure of a report).
  CHECK_THAT(script, Catch::Contains("index 0 using 1:($2/1) with lines lw 2 lc " + case_colour(1) +
                                     " title 'max_steps = 2e+06'"));
  CHECK_THAT(script, !Catch::Contains("max_steps = 100'"));
  const std::string png = bands_temp("plot.png");
  REQUIRE(test::run_sdem("plot --db " + db + " --quantity porosity --out " + png).code == 0);
  CHECK(std::filesystem::file_size(png) > 1000);
}

TEST_CASE("Long case parameters round-trip through summary and bands CSV and JSON", "[ensemble][stats]") {
  json doc = tiny();
  doc["realisations"] = 2;
  doc["stages"][1]["final_strain"] = 0.005;
  // A 10,000-character sweep value with commas and quotes (the VTK directory is unused here).
  std::string long_value(10000, 'a');
  long_value.replace(10, 7, ",\"q\",b");
  doc["sweep"] = {{"/vtk/directory", {long_value}}};
  const std::string study = write_study(doc, "long"), db = bands_temp("long.db");
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 0);
  const std::string parameters = json({{"/vtk/directory", long_value}}).dump();
  const Split csv = run_split("summary --db " + db + " --format csv");
  REQUIRE(csv.code == 0);
  const auto rows = parse_csv(csv.out);
  // Every scalar but the stiffness stage's exponents (no stiffness stage here).
  std::set<std::string> expected;
  for (const ScalarQuantity& s : scalar_quantities())
    if (s.name.find("_modulus_exponent") == std::string::npos) expected.insert(s.name);
  REQUIRE(rows.size() == 1 + expected.size());
  std::set<std::string> names;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    REQUIRE(rows[i].size() == 13);
    CHECK(rows[i][1] == parameters);
    CHECK(rows[i][4] == "2");  // asked
    CHECK(rows[i][5] == "0");  // not yet run
    names.insert(rows[i][6]);
    CHECK(std::stoi(rows[i][7]) == 2);
  }
  CHECK(names == expected);
  const Split js = run_split("summary --db " + db + " --format json");
  CHECK(json::parse(js.out)[0]["parameters"]["/vtk/directory"] == long_value);
  const Split bj = run_split("bands --db " + db + " --quantity porosity --format json");
  CHECK(json::parse(bj.out)["cases"][0]["parameters"]["/vtk/directory"] == long_value);
  const Split bc = run_split("bands --db " + db + " --quantity porosity");
  const auto band_rows = parse_csv(bc.out);
  CHECK(band_rows.size() >= 2);  // the header and at least one point
  for (const auto& row : band_rows) CHECK(row.size() == 9);
}

TEST_CASE("The scalar names are those a realisation stores", "[ensemble][stats]") {
  RealisationResult result;
  result.records = {LabRecord{}, LabRecord{}};
  result.stages = {StageSummary{}};
  for (double p : {1e5, 2e5}) {  // a stiffness stage adds the moduli's exponents
    LabRecord s;
    s.stage = "stiffness";
    s.stress_contacts = p * Mat3::Identity();
    s.bulk_modulus = s.shear_modulus = s.constrained_modulus = 1e8 * std::cbrt(p);
    result.records.push_back(s);
  }
  std::vector<std::string> names, declared;
  for (const auto& [name, value] : realisation_scalars(result)) names.push_back(name);
  for (const ScalarQuantity& s : scalar_quantities()) declared.push_back(s.name);
  CHECK(names == declared);
}

TEST_CASE("Refusals: compare cases and levels, study-wide sweeps, version-1 databases", "[ensemble][stats][input]") {
  const std::string db = bands_temp("refusals.db");
  const std::string study = write_study(tiny(), "refusals");
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 0);
  for (const std::string args : {"--case 0 --case 5", "--case 7 --case 1"}) {
    const Split r = run_split("compare --db " + db + " --quantity porosity " + args);
    CHECK(r.code == 2);
    CHECK(r.out.empty());  // refused before printing
    CHECK_THAT(r.err, Catch::Contains("--case: no case"));
  }
  for (const std::string level : {"1.5", "0", "-0.1", "1"}) {
    const Split r = run_split("compare --db " + db + " --quantity porosity --case 0 --case 1 --level " + level);
    CHECK(r.code == 2);
    CHECK(r.out.empty());
    CHECK_THAT(r.err, Catch::Contains("--level: must be in (0, 1)"));
  }
  test::expect_bad_input("bands --db " + db + " --quantity porosity --level 1.5", "--level: must be in (0, 1)");
  test::expect_bad_input("summary --db " + db + " --format xml", "--format: must be table, csv or json");
  for (const std::string key : {"/seed", "/realisations", "/database", "/name", "/stopping/level", "/paired"}) {
    json doc = tiny();
    doc["sweep"][key] = {1, 2};
    test::expect_bad_input("validate " + write_study(doc, "sweep_fixed"), "\"" + key + "\" cannot vary between cases");
  }
  // A version-1 database (records keyed by stage name) is refused by name and version.
  const std::string old = bands_temp("v1.db");
  {
    sql::Database d(old);
    d.exec(
        "CREATE TABLE study (id INTEGER PRIMARY KEY, name TEXT, spec TEXT); "
        "CREATE TABLE records (case_index INTEGER, stage TEXT); PRAGMA user_version = 1;");
  }
  for (const std::string cmd : {"bands --quantity porosity", "summary", "compare --quantity porosity --case 0 --case 1",
                                "plan --quantity porosity --half-width 0.01"})
    test::expect_bad_input(cmd + " --db " + old, "schema version 1");
}

TEST_CASE("Stopping rule: the same realisations for 1 and 2 threads and after a kill, and the band meets the target",
          "[ensemble][stats][stopping][slow]") {
  json doc = tiny();
  doc["realisations"] = 2;
  doc["stopping"] = {
      {"quantity", "porosity_initial"}, {"kind", "mean"}, {"relative_half_width", 0.004}, {"max_realisations", 8}};
  const std::string study = write_study(doc, "stopping");
  const std::string a = bands_temp("stop1.db"), b = bands_temp("stop2.db"), c = bands_temp("stop_killed.db");
  REQUIRE(test::run_sdem("validate " + study).code == 0);
  const test::CliResult r1 = test::run_sdem("run " + study + " --db " + a + " --threads 1");
  REQUIRE(r1.code == 0);
  CHECK_THAT(r1.out, Catch::Contains("case 1: n = "));
  REQUIRE(test::run_sdem("run " + study + " --db " + b + " --threads 2 --quiet").code == 0);
  const int killed = std::system(("SDEM_TEST_CRASH_IN_WRITE=3 " + std::string(SDEM_BINARY " run ") + study + " --db " +
                                  c + " --threads 2 --quiet > /dev/null 2>&1")
                                     .c_str());
  CHECK(WEXITSTATUS(killed) == 9);
  REQUIRE(test::run_sdem("run " + study + " --db " + c + " --threads 2 --quiet").code == 0);
  auto values = [](const std::string& db) {
    auto h = open_results(db);
    sql::Statement q(
        *h,
        "SELECT case_index, replicate, printf('%.17g', value) FROM scalars WHERE name = 'porosity_initial' "
        "ORDER BY 1, 2");
    std::vector<std::string> out;
    while (q.step()) out.push_back(q.column_text(0) + "|" + q.column_text(1) + "|" + q.column_text(2));
    return out;
  };
  CHECK(values(a) == values(b));
  CHECK(values(a) == values(c));
  // Independently: each case stopped at the first n >= 2 whose t-interval meets the target.
  auto h = open_results(a);
  for (int cs : {0, 1}) {
    sql::Statement q(*h,
                     "SELECT value FROM scalars WHERE name = 'porosity_initial' AND case_index = ? ORDER BY replicate");
    q.bind(1, cs);
    std::vector<double> v;
    while (q.step()) v.push_back(q.column_double(0));
    REQUIRE(v.size() >= 2);
    REQUIRE(v.size() <= 8);
    int first = -1;
    for (std::size_t n = 2; n <= v.size() && first < 0; ++n) {
      const SampleStats s = sample_stats(std::vector<double>(v.begin(), v.begin() + n));
      if (s.half_width() <= 0.004 * std::abs(s.mean)) first = static_cast<int>(n);
    }
    CHECK((first == static_cast<int>(v.size()) || (first < 0 && v.size() == 8)));
  }
  const Split sum = run_split("summary --db " + a + " --format json");
  CHECK(json::parse(sum.out)[0]["stopping"].contains("met"));
  test::expect_bad_input("run " + study + " --db " + bands_temp("shard.db") + " --shard 0/2",
                         "--shard: this study has a stopping rule");
  doc["realisations"] = 1;
  test::expect_bad_input("validate " + write_study(doc, "stop_min"), "/realisations: with a stopping rule");
}

TEST_CASE("Stopping rule: failed replicates count towards max_realisations, not towards n",
          "[ensemble][stats][stopping]") {
  json doc = tiny();
  doc["realisations"] = 2;
  doc["stopping"] = {{"quantity", "porosity"}, {"kind", "simultaneous"}, {"half_width", 1e-9}, {"max_realisations", 3}};
  // Case 0 fails every replicate (no equilibrium in 100 steps); case 1 cannot meet 1e-9.
  doc["sweep"] = json::parse(R"({"/stages/0/max_steps": [100, 2000000]})");
  const std::string study = write_study(doc, "stop_failing"), db = bands_temp("stop_failing.db");
  CHECK(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 1);
  auto h = open_results(db);
  for (int c : {0, 1}) {
    sql::Statement q(*h, "SELECT COUNT(*), SUM(status = 'failed') FROM realisations WHERE case_index = ?");
    q.bind(1, c);
    q.step();
    CHECK(q.column_int(0) == 3);  // stopped at max_realisations, failed ones included
    CHECK(q.column_int(1) == (c == 0 ? 3 : 0));
  }
  const Split s = run_split("summary --db " + db + " --format json");
  const json sum = json::parse(s.out);
  CHECK(sum[0]["stopping"]["done"] == 0);
  CHECK(sum[0]["stopping"]["failed"] == 3);
  CHECK(sum[0]["stopping"]["exhausted"] == true);
  CHECK(sum[1]["stopping"]["met"] == false);
  CHECK(sum[1]["stopping"]["exhausted"] == true);
  CHECK_THAT(run_split("summary --db " + db).out, Catch::Contains("max_realisations reached, target NOT met"));
}

TEST_CASE("sdem plan: the realisations a target needs, against a direct search", "[ensemble][stats][plan]") {
  const std::string db = bands_temp("plan.db");
  REQUIRE(test::run_sdem("run " + write_study(tiny(), "plan") + " --db " + db + " --quiet").code == 0);
  const Split p = run_split("plan --db " + db + " --quantity porosity_initial --half-width 1e-4 --format json");
  REQUIRE(p.code == 0);
  auto h = open_results(db);
  for (const auto& row : json::parse(p.out)) {
    sql::Statement q(*h, "SELECT value FROM scalars WHERE name = 'porosity_initial' AND case_index = ?");
    q.bind(1, row["case"].get<int>());
    std::vector<double> v;
    while (q.step()) v.push_back(q.column_double(0));
    const SampleStats s = sample_stats(v);
    CHECK(row["n"] == 2);
    CHECK(row["sd"].get<double>() == Approx(s.sd));
    CHECK(row["x"].is_null());
    int n = 2;
    while (boost::math::quantile(boost::math::students_t_distribution<double>(n - 1.0), 0.975) * s.sd / std::sqrt(n) >
           1e-4)
      ++n;
    CHECK(row["n_needed"] == n);
    CHECK(row["cpu_seconds"].get<double>() >= 0.0);
  }
  const Split curve = run_split("plan --db " + db +
                                " --quantity porosity --relative-half-width 0.001 --kind simultaneous --format json");
  REQUIRE(curve.code == 0);
  for (const auto& row : json::parse(curve.out)) {
    CHECK(row["stage"] == 1);
    CHECK(row["x"].is_number());
    CHECK(row["n_needed"].get<int>() >= 2);
  }
  test::expect_bad_input("plan --db " + db + " --quantity porosity", "give --half-width H or --relative-half-width R");
}

TEST_CASE("A lone point (the end of a stress-ended leg) leaves the shared points' band as it is",
          "[ensemble][stats][stages]") {
  CurveBlock shared;
  shared.x = {0.001, 0.002, 0.003};
  shared.values = {{{0, 1.0}, {1, 1.3}, {2, 0.8}}, {{0, 2.0}, {1, 2.1}, {2, 1.7}}, {{0, 3.2}, {1, 2.9}, {2, 3.0}}};
  CurveBlock with = shared;
  with.x.insert(with.x.begin() + 2, 0.0027);  // replicate 1 stopped here
  with.values.insert(with.values.begin() + 2, {{1, 2.6}});
  for (BandKind kind : {BandKind::mean, BandKind::prediction, BandKind::simultaneous}) {
    const BandBlock a = band_of(shared, kind, 0.95), b = band_of(with, kind, 0.95);
    INFO(to_string(kind));
    CHECK(b.method == a.method);
    CHECK(b.critical_value == a.critical_value);
    REQUIRE(b.points.size() == 4);
    for (std::size_t i = 0, j = 0; i < b.points.size(); ++i) {
      if (b.points[i].x == 0.0027) {
        CHECK(b.points[i].n == 1);
        CHECK(b.points[i].mean == 2.6);
        CHECK(std::isnan(b.points[i].lower));
        continue;
      }
      CHECK(b.points[i].lower == a.points[j].lower);
      CHECK(b.points[i].upper == a.points[j].upper);
      ++j;
    }
    CHECK(b.max_half_width() == a.max_half_width());
    CHECK(std::isfinite(b.max_half_width()));
  }
}

TEST_CASE("A load-unload-reload cycle plots as one curve, each leg in its direction", "[ensemble][stats][stages]") {
  auto block = [](int stage, std::vector<std::pair<double, std::size_t>> xn) {
    BandBlock b;
    b.stage = stage;
    for (const auto& [x, n] : xn) b.points.push_back({x, n, 10.0 * x, 0.1, 10.0 * x - 0.1, 10.0 * x + 0.1});
    return b;
  };
  BandSet set;
  set.quantity = "axial_stress";
  set.blocks = {block(0, {{0.0, 3}}), block(1, {{0.01, 3}, {0.02, 3}}),
                block(2, {{0.004, 1}, {0.005, 3}, {0.01, 3}, {0.015, 3}}),  // unloads to a stress: one lone end
                block(3, {{0.01, 3}, {0.02, 3}, {0.03, 3}})};
  std::istringstream data(band_plot_data(set));
  std::vector<double> xs;
  for (std::string line; std::getline(data, line);)
    if (!line.empty()) xs.push_back(std::stod(line));
  CHECK(xs == std::vector<double>{0.0, 0.01, 0.02, 0.015, 0.01, 0.005, 0.01, 0.02, 0.03});
}
