// The ensemble runner on the smoke study: identical databases for 1 and 2 threads, resume after
// a kill in the middle of a transaction (no loss, no duplicates), refusal of another study's
// database, statistics against exact values, and the SQL views against the command's numbers.
#include "ensemble/stats/stats.hpp"
#include "ensemble/store/store.hpp"

#include "tests/cli_support.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace sdem;

namespace {

int run(const std::string& args, std::string* output = nullptr) {
  const test::CliResult r = test::run_sdem(args);
  if (output) *output = r.out;
  return r.code;
}

std::string ens_temp(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("sdem_test_" + std::to_string(::getpid()) + "_" + name);
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + s);
  return p.string();
}

// Every row of a query, as text.
std::vector<std::string> rows(const std::string& db_path, const std::string& query) {
  auto db = open_results(db_path);
  sql::Statement q(*db, query);
  std::vector<std::string> out;
  while (q.step()) {
    std::string row;
    for (int i = 0; i < 8; ++i) row += q.column_text(i) + "|";
    out.push_back(row);
  }
  return out;
}

const std::string kSmokeStudy = std::string(SDEM_SOURCE_DIR "/studies/smoke.json");
// 2 cases x 2 realisations of 60 spheres: where the test is about the numbers, not the scale.
const std::string kTinyStudy = std::string(SDEM_TEST_DATA "/studies/tiny.json");
const std::string kTinyOtherStudy = std::string(SDEM_TEST_DATA "/studies/tiny-other.json");

}  // namespace

TEST_CASE("Smoke study: 1 and 2 threads give identical results", "[ensemble][determinism][slow]") {
  const std::string a = ens_temp("t1.db"), b = ens_temp("t2.db");
  REQUIRE(run("run " + kSmokeStudy + " --db " + a + " --threads 1 --quiet") == 0);
  REQUIRE(run("run " + kSmokeStudy + " --db " + b + " --threads 2 --quiet") == 0);
  const std::string records =
      "SELECT case_index, replicate, record_index, stage, x, quantity, printf('%.17g', value), 0 "
      "FROM records ORDER BY 1, 2, 3, 6";
  const auto ra = rows(a, records), rb = rows(b, records);
  // cases x replicates x records x quantities (the three moduli belong to stiffness stages only)
  CHECK(ra.size() == 2 * 3 * 9 * (record_quantities().size() - 3));
  CHECK(ra == rb);
  const std::string scalars =
      "SELECT case_index, replicate, name, printf('%.17g', value), 0, 0, 0, 0 FROM scalars ORDER BY 1, 2, 3";
  CHECK(rows(a, scalars) == rows(b, scalars));
  const std::string hist =
      "SELECT case_index, replicate, record_index, bin, count, printf('%.17g', mean_force), 0, 0 "
      "FROM histograms ORDER BY 1, 2, 3, 4";
  CHECK(rows(a, hist) == rows(b, hist));
}

TEST_CASE("A realisation whose thread count changes as it runs gives the same bits as on one thread",
          "[ensemble][determinism][threads]") {
  // The scheduler lends a run's idle threads to its last realisations (ThreadLender): a
  // realisation's thread count then changes at its resumable points. Here it cycles 1, 2, 3.
  std::vector<StudyCase> cases;
  read_study_file(kSmokeStudy, &cases);
  const StudySpec& spec = cases.at(1).spec;  // rough
  const RealisationResult one = run_realisation(spec, 42, 1, 0);
  int asked = 0;
  const RealisationResult changing =
      run_realisation(spec, 42, 1, 0, {}, nullptr, [&asked] { return 1 + (asked++ / 5) % 3; });
  CHECK(asked > 15);  // every count was used for a while
  REQUIRE(one.records.size() == changing.records.size());
  for (std::size_t i = 0; i < one.records.size(); ++i)
    for (const RecordQuantity& q : record_quantities()) {
      INFO("record " << i << " " << q.name);
      const double a = q.read(one.records[i]), b = q.read(changing.records[i]);
      CHECK((std::memcmp(&a, &b, sizeof a) == 0));
    }
  CHECK(one.records.back().step == changing.records.back().step);
}

TEST_CASE("A run's last realisations are lent the idle threads, with the bits of a one-thread run",
          "[ensemble][determinism][threads][slow]") {
  // 3 realisations on 2 threads: the third runs alone at the end and is lent the second thread.
  const std::string study = ens_temp("lend.json"), a = ens_temp("lend1.db"), b = ens_temp("lend2.db");
  {
    std::ifstream in(kSmokeStudy);
    nlohmann::json doc = nlohmann::json::parse(in);
    doc["sweep"] = {{"/roughness/relative", {0.01}}};
    doc["realisations"] = 3;
    std::ofstream(study) << doc.dump();
  }
  REQUIRE(run("run " + study + " --db " + a + " --threads 1 --quiet") == 0);
  const test::CliResult lent = test::run_sdem("run " + study + " --db " + b + " --threads 2");
  REQUIRE(lent.code == 0);
  INFO(lent.out);
  // The third starts when the first of the other two ends: unless both end within 100 steps
  // of each other, it is lent the thread that comes free.
  CHECK_THAT(lent.out, Catch::Contains("ran on up to 2 threads each"));
  const std::string records =
      "SELECT case_index, replicate, record_index, stage, x, quantity, printf('%.17g', value), 0 "
      "FROM records ORDER BY 1, 2, 3, 6";
  CHECK(rows(a, records) == rows(b, records));
}

TEST_CASE("A run killed mid-transaction resumes without loss or duplicates", "[ensemble][resume][slow]") {
  const std::string db = ens_temp("resume.db");
  // The third realisation's transaction is cut in the middle by the process's death (exit 9).
  CHECK(run("run " + kSmokeStudy + " --db " + db + " --threads 1 --quiet", nullptr) == 0);  // reference count
  const auto full = rows(db, "SELECT COUNT(*), 0, 0, 0, 0, 0, 0, 0 FROM records");
  const std::string db3 = ens_temp("resume3.db");
  const int killed = std::system(("SDEM_TEST_CRASH_IN_WRITE=3 " + std::string(SDEM_BINARY " run ") + kSmokeStudy +
                                  " --db " + db3 + " --threads 1 --quiet > /dev/null 2>&1")
                                     .c_str());
  CHECK(WEXITSTATUS(killed) == 9);
  CHECK(rows(db3, "SELECT COUNT(*), 0, 0, 0, 0, 0, 0, 0 FROM realisations")[0] == "2|0|0|0|0|0|0|0|");
  std::string out;
  CHECK(run("run " + kSmokeStudy + " --db " + db3 + " --threads 2", &out) == 0);
  CHECK_THAT(out, Catch::Contains("4 done, 0 failed, 2 already there"));
  CHECK(rows(db3, "SELECT COUNT(*), 0, 0, 0, 0, 0, 0, 0 FROM realisations")[0] == "6|0|0|0|0|0|0|0|");
  CHECK(rows(db3, "SELECT COUNT(*), 0, 0, 0, 0, 0, 0, 0 FROM records") == full);
  // Running again does nothing.
  CHECK(run("run " + kSmokeStudy + " --db " + db3, &out) == 0);
  CHECK_THAT(out, Catch::Contains("0 done, 0 failed, 6 already there"));
}

TEST_CASE("A database of another study is refused", "[ensemble][input]") {
  const std::string db = ens_temp("other.db");
  REQUIRE(run("run " + kTinyStudy + " --db " + db + " --quiet") == 0);
  std::string out;
  CHECK(run("run " + kTinyOtherStudy + " --db " + db + " --quiet", &out) == 2);
  CHECK_THAT(out, Catch::Contains("this database holds the results of a different study") &&
                      Catch::Contains("--new to replace it"));
}

TEST_CASE("Statistics against exact values", "[stats]") {
  // Student t quantiles from the standard table: t_0.975 with 4 and 9 degrees of freedom.
  CHECK(student_t_quantile(0.95, 4.0) == Approx(2.776445).epsilon(1e-6));
  CHECK(student_t_quantile(0.95, 9.0) == Approx(2.262157).epsilon(1e-6));
  const SampleStats s = sample_stats({1.0, 2.0, 3.0, 4.0, 5.0});
  CHECK(s.mean == 3.0);
  CHECK(s.sd == Approx(std::sqrt(2.5)));
  CHECK(s.upper - s.mean == Approx(2.776445 * std::sqrt(2.5) / std::sqrt(5.0)).epsilon(1e-6));
  CHECK(s.mean - s.lower == Approx(s.upper - s.mean));
  // One value: the mean, and no spread or interval (undefined, not zero-width).
  const SampleStats one = sample_stats({4.2});
  CHECK(one.mean == 4.2);
  CHECK(std::isnan(one.sd));
  CHECK(std::isnan(one.lower));
  CHECK(std::isnan(one.upper));
}

TEST_CASE("The SQL views agree with sdem summary", "[ensemble][stats]") {
  const std::string db = ens_temp("views.db");
  REQUIRE(run("run " + kTinyStudy + " --db " + db + " --quiet") == 0);
  std::string json;
  REQUIRE(run("summary --db " + db + " --format json", &json) == 0);
  const auto doc = nlohmann::json::parse(json);
  auto h = open_results(db);
  sql::Statement q(*h, "SELECT case_index, name, n, mean, sd FROM scalar_stats");
  int compared = 0;
  while (q.step()) {
    const auto& sc = doc[static_cast<std::size_t>(q.column_int(0))]["scalars"][q.column_text(1)];
    CHECK(sc["n"].get<int>() == q.column_int(2));
    CHECK(sc["mean"].get<double>() == Approx(q.column_double(3)).epsilon(1e-12).margin(1e-300));
    CHECK(sc["sd"].get<double>() ==
          Approx(q.column_double(4)).epsilon(1e-6).margin(1e-9 * std::abs(q.column_double(3)) + 1e-300));
    ++compared;
  }
  CHECK(compared > 20);
}

TEST_CASE("sdem bands: intervals from the stored curves", "[ensemble][stats]") {
  const std::string db = ens_temp("bands.db");
  REQUIRE(run("run " + kTinyStudy + " --db " + db + " --quiet") == 0);
  std::string csv;
  REQUIRE(run("bands --db " + db + " --quantity porosity", &csv) == 0);
  CHECK_THAT(csv, Catch::StartsWith("case,stage,x,n,mean,sd,lower,upper,clipped\n"));
  // Recompute one point from the raw records.
  auto h = open_results(db);
  sql::Statement q(*h, "SELECT value FROM records WHERE case_index = 1 AND quantity = 'porosity' AND x = 0.005");
  std::vector<double> v;
  while (q.step()) v.push_back(q.column_double(0));
  REQUIRE(v.size() == 2);
  const SampleStats s = sample_stats(v);
  char expected[200];
  std::snprintf(expected, sizeof expected, "1,1,0.005,2,%.10g,%.10g,%.10g,%.10g,0\n", s.mean, s.sd, s.lower, s.upper);
  CHECK_THAT(csv, Catch::Contains(expected));
  // Prediction band: mean +- t sd sqrt(1 + 1/n), wider than the band of the mean.
  std::string pred;
  REQUIRE(run("bands --db " + db + " --quantity porosity --kind prediction --format json", &pred) == 0);
  const auto p = nlohmann::json::parse(pred);
  bool found = false;
  for (const auto& block : p["cases"]) {
    if (block["case"] != 1 || block["stage"] != 1) continue;
    CHECK(block["method"] == "prediction-t");
    for (const auto& pt : block["points"])
      if (std::abs(pt["x"].get<double>() - 0.005) < 1e-12) {
        found = true;
        CHECK(pt["upper"].get<double>() - pt["mean"].get<double>() ==
              Approx(student_t_quantile(0.95, 1.0) * s.sd * std::sqrt(1.0 + 1.0 / 2.0)));
      }
  }
  CHECK(found);
  // Simultaneous band: deterministic, the same twice.
  std::string sim1, sim2;
  REQUIRE(run("bands --db " + db + " --quantity axial_stress --kind simultaneous", &sim1) == 0);
  REQUIRE(run("bands --db " + db + " --quantity axial_stress --kind simultaneous", &sim2) == 0);
  CHECK(sim1 == sim2);
  std::string bad;
  CHECK(run("bands --db " + db + " --quantity porosty", &bad) == 2);
  CHECK_THAT(bad, Catch::Contains("--quantity: unknown quantity 'porosty'; use one of axial_strain"));
}

TEST_CASE("Merged shards equal a single run, and shards of another study are refused", "[ensemble][shard][slow]") {
  const std::string whole = ens_temp("whole.db"), s0 = ens_temp("s0.db"), s1 = ens_temp("s1.db"),
                    s2 = ens_temp("s2.db"), merged = ens_temp("merged.db");
  REQUIRE(run("run " + kTinyStudy + " --db " + whole + " --quiet") == 0);
  REQUIRE(run("run " + kTinyStudy + " --db " + s0 + " --shard 0/3 --quiet") == 0);
  REQUIRE(run("run " + kTinyStudy + " --db " + s1 + " --shard 1/3 --quiet") == 0);
  REQUIRE(run("run " + kTinyStudy + " --db " + s2 + " --shard 2/3 --quiet") == 0);
  std::string out;
  REQUIRE(run("merge " + merged + " " + s0 + " " + s1 + " " + s2 + " " + s1, &out) == 0);  // s1 twice
  // 2 cases x 2 replicates; shard 1 of 3 holds (case + replicate) mod 3 = 1: (0, 1) and (1, 0).
  CHECK_THAT(out, Catch::Contains("4 realisation(s) added, 2 already there"));
  for (const std::string& q :
       {std::string("SELECT case_index, replicate, record_index, stage, x, quantity, printf('%.17g', value), 0 FROM "
                    "records ORDER BY 1, 2, 3, 6"),
        std::string(
            "SELECT case_index, replicate, name, printf('%.17g', value), 0, 0, 0, 0 FROM scalars ORDER BY 1, 2, 3"),
        std::string("SELECT case_index, replicate, status, seed, steps, 0, 0, 0 FROM realisations ORDER BY 1, 2")}) {
    CHECK(rows(merged, q) == rows(whole, q));
  }
  const std::string other = ens_temp("other_study.db");
  REQUIRE(run("run " + kTinyOtherStudy + " --db " + other + " --quiet") == 0);
  CHECK(run("merge " + ens_temp("m2.db") + " " + s0 + " " + other, &out) == 2);
  CHECK_THAT(out, Catch::Contains("holds the results of a different study"));
  // The output named again as an input (the same file under another name too): refused at once,
  // where it waited 10 s on its own lock (the command-line fuzzer found it).
  const std::string before = rows(merged, "SELECT COUNT(*), 0, 0, 0, 0, 0, 0, 0 FROM records").front();
  CHECK(run("merge " + merged + " " + s0 + " " + merged, &out) == 2);
  CHECK_THAT(out, Catch::Contains(merged + ": is the output database itself"));
  const std::string alias =
      std::filesystem::path(merged).parent_path().string() + "/./" + std::filesystem::path(merged).filename().string();
  CHECK(run("merge " + merged + " " + alias, &out) == 2);
  CHECK_THAT(out, Catch::Contains("is the output database itself"));
  CHECK(rows(merged, "SELECT COUNT(*), 0, 0, 0, 0, 0, 0, 0 FROM records").front() == before);
}

TEST_CASE("A failing realisation is recorded with its reason, and the rest goes on", "[ensemble][failure]") {
  // max_steps 100 cannot bring the cloud to equilibrium: every isotropic stage fails.
  const std::string study = ens_temp("failing.json"), db = ens_temp("failing.db");
  {
    std::ofstream f(study);
    f << R"({"name": "failing", "realisations": 2, "material": {"youngs_modulus": 5e8},
             "particles": {"count": 40, "radius": {"mean": 0.005, "relative_sd": 0.1}},
             "stages": [{"type": "isotropic", "pressure": 1e5, "max_steps": 100}]})";
  }
  std::string out;
  CHECK(run("run " + study + " --db " + db, &out) == 1);  // some failed
  CHECK_THAT(out, Catch::Contains("0 done, 2 failed"));
  const auto r = rows(db, "SELECT status, error, 0, 0, 0, 0, 0, 0 FROM realisations ORDER BY replicate");
  REQUIRE(r.size() == 2);
  CHECK_THAT(r[0], Catch::StartsWith("failed|isotropic: not in equilibrium after 100 steps"));
}

TEST_CASE("sdem compare: paired differences over the same replicates", "[ensemble][stats]") {
  const std::string db = ens_temp("compare.db");
  REQUIRE(run("run " + kTinyStudy + " --db " + db + " --quiet") == 0);
  std::string csv;
  REQUIRE(run("compare --db " + db + " --quantity final_porosity --case 0 --case 1", &csv) == 0);
  auto h = open_results(db);
  sql::Statement q(*h,
                   "SELECT b.value - a.value FROM scalars a JOIN scalars b ON a.replicate = b.replicate "
                   "AND a.name = b.name WHERE a.name = 'final_porosity' AND a.case_index = 0 AND b.case_index = 1");
  std::vector<double> d;
  while (q.step()) d.push_back(q.column_double(0));
  REQUIRE(d.size() == 2);
  const SampleStats s = sample_stats(d);
  char expected[200];
  std::snprintf(expected, sizeof expected, "2,%.10g,%.10g,%.10g,%.10g\n", s.mean, s.sd, s.lower, s.upper);
  CHECK(csv == std::string("n,mean_difference,sd,lower,upper\n") + expected);
}
