// Provenance: `sdem --version` names the commit git reports for the source tree; every `sdem run`
// and `sdem merge` leaves one row in the database's `runs` table, with the machine as the kernel
// describes it, the command line and the exit status; merge copies the shards' rows once; and
// `--shard auto` takes K and N from a Slurm job array's variables, refusing what does not map.
#include "ensemble/cli/app.hpp"
#include "ensemble/store/store.hpp"

#include "tests/cli_support.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

using namespace sdem;

namespace {

const std::string kTinyProv = std::string(SDEM_TEST_DATA "/studies/tiny.json");

std::string prov_temp(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("sdem_prov_" + std::to_string(::getpid()) + "_" + name);
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + s);
  return p.string();
}

// The first line a shell command prints (trailing newline removed).
std::string shell_line(const std::string& command) {
  std::string out = test::run_shell(command).out;
  out.erase(std::find(out.begin(), out.end(), '\n'), out.end());
  while (!out.empty() && out.back() == '\r') out.pop_back();
  return out;
}

std::vector<RunRecord> runs_of(const std::string& db) {
  auto h = open_results(db);
  return read_runs(*h);
}

// Sets the variables for this scope, and unsets every Slurm array variable afterwards.
struct SlurmArray {
  SlurmArray(const char* id, const char* min, const char* max, const char* count, const char* step) {
    const char* names[] = {"SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX",
                           "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_STEP"};
    const char* values[] = {id, min, max, count, step};
    for (int i = 0; i < 5; ++i)
      if (values[i]) ::setenv(names[i], values[i], 1);
  }
  ~SlurmArray() {
    for (const char* n : {"SLURM_ARRAY_TASK_ID", "SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX",
                          "SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_STEP"})
      ::unsetenv(n);
  }
};

}  // namespace

TEST_CASE("sdem --version names the commit git reports, the compiler and the flags", "[provenance][cli]") {
  const test::CliResult r = test::run_sdem("--version");
  REQUIRE(r.code == 0);
  INFO(r.out);
  CHECK_THAT(r.out, Catch::StartsWith("sdem "));
  CHECK_THAT(r.out, Catch::Contains("GNU "));  // the compiler of this build (g++)
  CHECK_THAT(r.out, Catch::Contains("native="));
  CHECK_THAT(r.out, Catch::Contains("sanitize="));
  const std::string src = SDEM_SOURCE_DIR;
  const std::string commit = shell_line("git -C '" + src + "' rev-parse --short=12 HEAD 2>/dev/null");
  if (commit.empty()) {
    WARN("not a git checkout: the commit is \"unknown\"");
    CHECK_THAT(r.out, Catch::Contains("commit unknown"));
  } else {
    CHECK_THAT(r.out, Catch::Contains("commit " + commit));
  }
}

TEST_CASE("Each run and merge leaves one runs row: machine, command, threads, shard, exit status",
          "[provenance][ensemble]") {
  const std::string s0 = prov_temp("s0.db"), s1 = prov_temp("s1.db"), merged = prov_temp("merged.db");
  const std::string cmd0 = "run " + kTinyProv + " --db " + s0 + " --shard 0/2 --threads 2 --quiet";
  REQUIRE(test::run_sdem(cmd0).code == 0);
  REQUIRE(test::run_sdem("run " + kTinyProv + " --db " + s1 + " --shard 1/2 --threads 1 --quiet").code == 0);
  // A second run of a finished shard is a run too: nothing to do, exit 0, a second row.
  REQUIRE(test::run_sdem(cmd0).code == 0);

  const auto rows0 = runs_of(s0);
  REQUIRE(rows0.size() == 2);
  const RunRecord& a = rows0[0];
  CHECK(a.kind == "run");
  CHECK(a.command == std::string(SDEM_BINARY " ") + cmd0);
  CHECK(a.threads == 2);
  CHECK(a.shard == "0/2");
  CHECK(a.exit_status == 0);
  CHECK(a.source.empty());
  CHECK(a.started <= a.ended);  // ISO 8601 UTC strings order as times
  CHECK(rows0[0].started <= rows0[1].started);
  // The machine as the kernel and the C library describe it, read independently here.
  const std::string cpu = shell_line("sed -n 's/^model name[[:space:]]*: *//p' /proc/cpuinfo | head -n 1");
  CHECK(a.cpu == (cpu.empty() ? std::string("unknown") : cpu));
  CHECK(a.cores == std::stoi(shell_line("nproc")));
  CHECK(a.host == shell_line("hostname"));
  CHECK_THAT(a.sdem_version, Catch::StartsWith(test::run_sdem("--version").out.substr(0, 20)));

  REQUIRE(test::run_sdem("merge " + merged + " " + s0 + " " + s1).code == 0);
  REQUIRE(test::run_sdem("merge " + merged + " " + s1).code == 0);  // again: no row copied twice
  const auto m = runs_of(merged);
  REQUIRE(m.size() == 5);  // the first merge, the shards' 3 runs, the second merge
  CHECK(m[0].kind == "merge");
  CHECK(m[0].exit_status == 0);
  CHECK(m[0].threads == 0);
  int from_s0 = 0, from_s1 = 0;
  for (const RunRecord& r : m) {
    from_s0 += r.source == s0;
    from_s1 += r.source == s1;
  }
  CHECK(from_s0 == 2);
  CHECK(from_s1 == 1);
  CHECK(m[4].kind == "merge");
  CHECK(m[4].command == std::string(SDEM_BINARY " merge ") + merged + " " + s1);

  // sdem summary shows them.
  const test::CliResult s = test::run_sdem("summary --db " + merged);
  REQUIRE(s.code == 0);
  CHECK_THAT(s.out, Catch::Contains("runs (the runs table):"));
  CHECK_THAT(s.out, Catch::Contains("shard 1/2"));
  CHECK_THAT(s.out, Catch::Contains("copied from " + s1));
}

TEST_CASE("A run's exit status is recorded: failures give 1", "[provenance][ensemble][failure]") {
  // max_steps 100 cannot bring the cloud to equilibrium: every realisation fails.
  const std::string study = prov_temp("failing.json"), db = prov_temp("failing.db");
  {
    FILE* f = std::fopen(study.c_str(), "w");
    REQUIRE(f != nullptr);
    std::fputs(R"({"name": "failing", "realisations": 1, "material": {"youngs_modulus": 5e8},
               "particles": {"count": 40, "radius": {"mean": 0.005, "relative_sd": 0.1}},
               "stages": [{"type": "isotropic", "pressure": 1e5, "max_steps": 100}]})",
               f);
    std::fclose(f);
  }
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 1);
  const auto r = runs_of(db);
  REQUIRE(r.size() == 1);
  CHECK(r[0].exit_status == 1);
  CHECK_FALSE(r[0].ended.empty());
  CHECK(describe_exit(r[0]) == "failures (exit 1)");
}

TEST_CASE("sdem run --shard auto: K = (ID - MIN) / STEP of COUNT from a Slurm array, refusals otherwise",
          "[provenance][cli][shard]") {
  {
    SlurmArray env("7", "4", "9", "6", "1");  // --array=4-9, task 7
    CHECK(cli::parse_shard("auto") == std::pair<int, int>(3, 6));
  }
  {
    SlurmArray env("0", "0", "0", "1", "1");  // a one-task array
    CHECK(cli::parse_shard("auto") == std::pair<int, int>(0, 1));
  }
  {
    SlurmArray env("4", "0", "8", "5", "2");  // --array=0-8:2, task 4: the third of five
    CHECK(cli::parse_shard("auto") == std::pair<int, int>(2, 5));
  }
  {
    SlurmArray env("3", "0", "7", "8", nullptr);  // an older Slurm without the step: 1
    CHECK(cli::parse_shard("auto") == std::pair<int, int>(3, 8));
  }
  const auto refused = [](const std::string& message) {
    CHECK_THROWS_WITH(cli::parse_shard("auto"), Catch::Contains(message));
  };
  {
    SlurmArray env("3", "0", "7", "5", "1");  // --array=0-3,7: not one range
    refused("not one arithmetic range");
  }
  {
    SlurmArray env(nullptr, nullptr, nullptr, nullptr, nullptr);  // not in a job array
    refused("none of SLURM_ARRAY_TASK_ID");
  }
  {
    SlurmArray env("x1", "0", "1", "2", "1");
    refused("is not a whole number");
  }
  // The command line exits 2, writing nothing.
  const std::string db = prov_temp("auto.db");
  test::expect_bad_input("run " + kTinyProv + " --db " + db + " --shard auto", "no job array task");
  CHECK_FALSE(std::filesystem::exists(db));
}
