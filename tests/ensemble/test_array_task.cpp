// `--shard auto` for every scheduler (issue 37, item 3; docs/CLUSTER.md): each scheduler's
// variables, as its documentation defines them, give K = (index - first) / step of N; the
// refusals name the variable and the fix; and three array tasks of each scheduler plus a merge
// give the tables of a single run.
#include "ensemble/io/array_task.hpp"

#include "tests/cli_support.hpp"
#include "tests/db_support.hpp"

#include <catch2/catch.hpp>

#include <map>
#include <string>
#include <vector>

using namespace sdem;

namespace {

using Vars = std::map<std::string, std::string>;

ArrayTask task(const Vars& vars, std::optional<int> count = std::nullopt, const std::string& scheduler = "") {
  return array_task(
      [&](const char* name) {
        const auto it = vars.find(name);
        return it == vars.end() ? static_cast<const char*>(nullptr) : it->second.c_str();
      },
      count, scheduler);
}

// Each scheduler's variables for task `t` (0, 1, 2) of a three-task array, as its own
// documentation sets them, with the first index and step each uses by default or in the examples
// of docs/CLUSTER.md; and the `/N` its form needs.
struct Case {
  std::string scheduler;
  Vars vars;
  std::optional<int> count;
};
std::vector<Case> three_tasks(int t) {
  const std::string s = std::to_string(t);
  return {
      {"slurm",  // sbatch --array=0-4:2
       {{"SLURM_ARRAY_TASK_ID", std::to_string(2 * t)},
        {"SLURM_ARRAY_TASK_MIN", "0"},
        {"SLURM_ARRAY_TASK_MAX", "4"},
        {"SLURM_ARRAY_TASK_STEP", "2"},
        {"SLURM_ARRAY_TASK_COUNT", "3"}},
       std::nullopt},
      {"pbs", {{"PBS_ARRAY_INDEX", s}}, 3},  // qsub -J 0-2
      {"torque", {{"PBS_ARRAYID", s}}, 3},   // qsub -t 0-2
      {"lsf",                                // bsub -J "sdem[1-3]"
       {{"LSB_JOBINDEX", std::to_string(t + 1)}, {"LSB_JOBNAME", "sdem[1-3]"}, {"LSB_JOBINDEX_END", "3"}},
       std::nullopt},
      {"sge",  // qsub -t 1-5:2
       {{"SGE_TASK_ID", std::to_string(1 + 2 * t)},
        {"SGE_TASK_FIRST", "1"},
        {"SGE_TASK_LAST", "5"},
        {"SGE_TASK_STEPSIZE", "2"}},
       std::nullopt},
      {"kubernetes", {{"JOB_COMPLETION_INDEX", s}}, 3},  // completions: 3, completionMode: Indexed
      {"aws-batch", {{"AWS_BATCH_JOB_ARRAY_INDEX", s}, {"AWS_BATCH_JOB_ARRAY_SIZE", "3"}}, std::nullopt},
      {"flux", {{"FLUX_JOB_CC", s}}, 3},  // flux submit --cc=0-2
  };
}

std::string env_prefix(const Vars& vars) {
  std::string cmd = "env";
  for (const ArrayScheduler& s : array_schedulers()) cmd += " -u " + s.index;
  for (const char* v : {"SLURM_ARRAY_TASK_MIN", "SLURM_ARRAY_TASK_MAX", "SLURM_ARRAY_TASK_STEP",
                        "SLURM_ARRAY_TASK_COUNT", "LSB_JOBNAME", "LSB_JOBINDEX_END", "LSB_JOBINDEX_STEP",
                        "SGE_TASK_FIRST", "SGE_TASK_LAST", "SGE_TASK_STEPSIZE", "AWS_BATCH_JOB_ARRAY_SIZE"})
    cmd += std::string(" -u ") + v;
  for (const auto& [k, v] : vars) cmd += " " + k + "='" + v + "'";
  return cmd + " ";
}

}  // namespace

TEST_CASE("sdem run --shard auto: each scheduler's three tasks are shards 0, 1 and 2 of 3", "[shard][scheduler]") {
  for (int t = 0; t < 3; ++t)
    for (const Case& c : three_tasks(t)) {
      INFO(c.scheduler << " task " << t);
      const ArrayTask a = task(c.vars, c.count);
      CHECK(a.scheduler == c.scheduler);
      CHECK(a.k == t);
      CHECK(a.n == 3);
      CHECK(task(c.vars, c.count, c.scheduler).k == t);  // --scheduler names the same one
    }
}

TEST_CASE("sdem run --shard auto: the refusals name the variable and the fix", "[shard][scheduler]") {
  const auto refused = [](const Vars& v, std::optional<int> count, const std::string& scheduler,
                          const std::string& message) {
    INFO(message);
    CHECK_THROWS_WITH(task(v, count, scheduler), Catch::Contains(message));
  };
  refused({}, std::nullopt, "", "none of SLURM_ARRAY_TASK_ID, PBS_ARRAY_INDEX, PBS_ARRAYID, LSB_JOBINDEX");
  // Not an array task: LSF's index 0, Grid Engine's "undefined".
  refused({{"LSB_JOBINDEX", "0"}, {"LSB_JOBNAME", "sdem"}}, std::nullopt, "", "not an array task");
  refused({{"SGE_TASK_ID", "undefined"}}, std::nullopt, "", "not an array task");
  // No count exposed: auto/N is needed, and the index must lie below it.
  refused({{"PBS_ARRAY_INDEX", "1"}}, std::nullopt, "", "give --shard auto/N");
  refused({{"JOB_COMPLETION_INDEX", "1"}}, std::nullopt, "", "give --shard auto/N");
  refused({{"FLUX_JOB_CC", "3"}}, 3, "", "beyond the 3 tasks");
  // A count the scheduler exposes and --shard auto/N contradicts.
  refused({{"AWS_BATCH_JOB_ARRAY_INDEX", "1"}, {"AWS_BATCH_JOB_ARRAY_SIZE", "4"}}, 3, "", "the array has 4 tasks");
  // Index lists: not one arithmetic range.
  refused({{"LSB_JOBINDEX", "5"}, {"LSB_JOBNAME", "sdem[1,5,7]"}}, std::nullopt, "", "not one arithmetic range");
  refused({{"SLURM_ARRAY_TASK_ID", "5"},
           {"SLURM_ARRAY_TASK_MIN", "1"},
           {"SLURM_ARRAY_TASK_MAX", "7"},
           {"SLURM_ARRAY_TASK_COUNT", "3"}},
          std::nullopt, "", "not one arithmetic range");
  // An index off the array's grid.
  refused({{"SGE_TASK_ID", "2"}, {"SGE_TASK_FIRST", "1"}, {"SGE_TASK_LAST", "5"}, {"SGE_TASK_STEPSIZE", "2"}},
          std::nullopt, "", "is not an index of the array");
  // Two schedulers' variables: --scheduler decides, and must name a known one whose variable is set.
  const Vars both = {{"PBS_ARRAYID", "1"}, {"JOB_COMPLETION_INDEX", "2"}};
  refused(both, 3, "", "more than one scheduler");
  CHECK(task(both, 3, "torque").k == 1);
  CHECK(task(both, 3, "kubernetes").k == 2);
  refused(both, 3, "moab", "--scheduler: must be one of");
  refused(both, 3, "flux", "FLUX_JOB_CC is not set");
  refused({{"PBS_ARRAY_INDEX", "x"}}, 3, "", "not a whole number");
}

TEST_CASE("sdem run --shard auto: three array tasks of each scheduler and a merge give a single run's tables",
          "[shard][scheduler][cli][slow]") {
  const std::string dir = test::scratch_dir("schedulers", "arrays");
  const std::string study = SDEM_TEST_DATA "/studies/tiny.json", single = dir + "/single.db";
  REQUIRE(test::run_sdem("run " + study + " --db " + single + " --quiet").code == 0);
  const std::vector<std::string> expected = test::table_rows(single);
  const std::vector<Case> schedulers = three_tasks(0);
  for (std::size_t i = 0; i < schedulers.size(); ++i) {
    const Case& c = schedulers[i];
    INFO(c.scheduler);
    std::string shards;
    for (int t = 0; t < 3; ++t) {
      const Case ct = three_tasks(t)[i];
      const std::string db = dir + "/" + c.scheduler + std::to_string(t) + ".db";
      const std::string shard = c.count ? "auto/" + std::to_string(*c.count) : "auto";
      const test::CliResult r = test::run_shell(env_prefix(ct.vars) + SDEM_BINARY " run " + study + " --db " + db +
                                                " --shard " + shard + " --quiet 2>&1");
      INFO(r.out);
      REQUIRE(r.code == 0);
      shards += " " + db;
    }
    const std::string merged = dir + "/" + c.scheduler + "-merged.db";
    REQUIRE(test::run_sdem("merge " + merged + shards).code == 0);
    CHECK(test::table_rows(merged) == expected);
  }
  // The command line refuses a task that is none, writing nothing.
  test::expect_bad_input("run " + study + " --db " + dir + "/none.db --shard auto/2 --scheduler sge",
                         "SGE_TASK_ID is not set");
  test::expect_bad_input("run " + study + " --db " + dir + "/none.db --shard 0/2 --scheduler sge", "--scheduler");
  test::expect_bad_input("run " + study + " --db " + dir + "/none.db --shard auto/0", "auto/N");
  CHECK_FALSE(std::filesystem::exists(dir + "/none.db"));
}
