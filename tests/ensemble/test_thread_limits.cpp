// Threads within the CPUs this process may use (its affinity mask, as taskset or a Slurm cgroup
// sets it): --threads above them and --threads x simulation/threads above them are capped at run
// time with sdem's own warning, the runs table records what ran, and the stored study is the
// file's (the same study on a node with fewer cores).
#include "ensemble/store/store.hpp"

#include "tests/cli_support.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

using namespace sdem;

namespace {

std::string limits_temp(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("sdem_limits_" + std::to_string(::getpid()) + "_" + name);
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + s);
  return p.string();
}

int run_threads_of(const std::string& db) {
  auto h = open_results(db);
  sql::Statement q(*h, "SELECT threads FROM runs ORDER BY run_id DESC LIMIT 1");
  REQUIRE(q.step());
  return static_cast<int>(q.column_int(0));
}

int cpus() {
  const test::CliResult n = test::run_shell("nproc");
  return std::stoi(n.out);
}

const std::string kTinyLimits = std::string(SDEM_TEST_DATA "/studies/tiny.json");

// sdem under `taskset -c CPUS`, with stderr merged (appended piece by piece: GCC 12's
// -Warray-bounds false positive on chains of + from a literal).
test::CliResult under_taskset(const std::string& cpus_list, const std::string& args) {
  std::string command = "taskset -c ";
  command += cpus_list;
  command += " ";
  command += SDEM_BINARY;
  command += " ";
  command += args;
  command += " 2>&1";
  return test::run_shell(command);
}

}  // namespace

TEST_CASE("A --threads above the CPUs this process may use is capped with a warning", "[cli][threads][reliability]") {
  const int n = cpus();  // nproc reads the affinity mask, as sdem does
  const std::string db = limits_temp("many.db");
  const test::CliResult r = test::run_sdem("run " + kTinyLimits + " --db " + db + " --threads 100000");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("--threads 100000 is more than the " + std::to_string(n) + " CPU(s)"));
  CHECK(run_threads_of(db) == n);
  CHECK(test::run_sdem("run " + kTinyLimits + " --db " + db + " --threads -1").code == 2);
  // The report's gnuplot processes likewise.
  const test::CliResult rp = test::run_sdem("report --db " + db + " --out " + db + ".html --threads 100000");
  CHECK(rp.code == 0);
  CHECK_THAT(rp.out, Catch::Contains("sdem report: warning: --threads 100000"));
}

TEST_CASE("Under taskset, realisations x simulation/threads fit the mask, and the stored study is the file's",
          "[cli][threads][reliability][slow]") {
  if (test::run_shell("command -v taskset >/dev/null 2>&1").code != 0) {
    test::skip("taskset (util-linux) is not installed");
    return;
  }
  // One CPU: 4 realisations at once become 1.
  const std::string one = limits_temp("one.db");
  const test::CliResult a = under_taskset("0", "run " + kTinyLimits + " --db " + one + " --threads 4");
  INFO(a.out);
  REQUIRE(a.code == 0);
  CHECK_THAT(a.out, Catch::Contains("--threads 4 is more than the 1 CPU(s) this process may use"));
  CHECK(run_threads_of(one) == 1);
  // simulation/threads 3 on one CPU: each realisation on 1, and the study as written.
  const std::string study = limits_temp("inner.json"), inner = limits_temp("inner.db");
  {
    std::ifstream in(kTinyLimits);
    nlohmann::json doc = nlohmann::json::parse(in);
    doc["simulation"]["threads"] = 3;
    std::ofstream(study) << doc.dump();
  }
  const test::CliResult b = under_taskset("0", "run " + study + " --db " + inner + " --threads 1");
  INFO(b.out);
  REQUIRE(b.code == 0);
  CHECK_THAT(b.out, Catch::Contains("simulation/threads 3 is more than the 1 CPU(s)"));
  {
    auto h = open_results(inner);
    sql::Statement q(*h, "SELECT spec FROM study");
    REQUIRE(q.step());
    CHECK(nlohmann::json::parse(q.column_text(0)).at("simulation").at("threads") == 3);
  }
  // The same database resumes on a wider mask as the same study (nothing to run).
  const test::CliResult c = test::run_sdem("run " + study + " --db " + inner);
  CHECK(c.code == 0);
  CHECK_THAT(c.out, Catch::Contains("0 to run"));
  if (cpus() >= 2) {  // 2 realisations x simulation/threads 2 on two CPUs: one at once
    const std::string two = limits_temp("two.db");
    const test::CliResult d = under_taskset("0,1", "run " + study + " --db " + two + " --threads 2");
    INFO(d.out);
    REQUIRE(d.code == 0);
    CHECK_THAT(d.out, Catch::Contains("simulation/threads 3 is more than the 2 CPU(s)"));
    CHECK_THAT(d.out, Catch::Contains("2 realisation(s) at once x simulation/threads 2 is more than the 2"));
    CHECK(run_threads_of(two) == 1);
  }
}
