#include "ensemble/io/array_task.hpp"

#include "engine/core/error.hpp"

#include <algorithm>

namespace sdem {
namespace {

[[noreturn]] void fail(const std::string& what) { throw InputError("--shard auto: " + what); }

// The variables of one scheduler, read strictly.
struct Variables {
  const Environment& env;
  const char* value(const char* name) const {
    const char* v = env(name);
    return v && *v ? v : nullptr;
  }
  // A whole number >= 0 (at most 9 digits); nullopt when unset and not required.
  std::optional<long> number(const char* name, bool required, const std::string& how) const {
    const char* v = value(name);
    if (!v) {
      if (required) fail(std::string(name) + " is not set: " + how);
      return std::nullopt;
    }
    const std::string t = v;
    if (t.size() > 9 || !std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; }))
      fail(std::string(name) + " = \"" + t.substr(0, 40) + "\" is not a whole number >= 0");
    return std::stol(t);
  }
};

// K = (index - first) / step of N, checked.
ArrayTask finish(const std::string& scheduler, const std::string& index_name, long index, long first, long step,
                 std::optional<long> tasks, std::optional<int> count, const std::string& how) {
  if (step < 1) fail(index_name + ": the array's step is " + std::to_string(step) + "; " + how);
  if (index < first || (index - first) % step != 0)
    fail(index_name + " = " + std::to_string(index) + " is not an index of the array (first " + std::to_string(first) +
         ", step " + std::to_string(step) + "); " + how);
  if (tasks && count && *tasks != *count)
    fail("the array has " + std::to_string(*tasks) + " tasks, --shard auto/" + std::to_string(*count) + " says " +
         std::to_string(*count) + ": leave out /N or make it agree");
  if (!tasks && !count)
    fail(index_name + " does not say how many tasks the array has: give --shard auto/N (" + how + ")");
  const long n = tasks ? *tasks : *count;
  const long k = (index - first) / step;
  if (n < 1 || n > 1'000'000) fail("the array's " + std::to_string(n) + " tasks: must be 1 to 1000000");
  if (k >= n)
    fail(index_name + " = " + std::to_string(index) + " is task " + std::to_string(k) + ", beyond the " +
         std::to_string(n) + " tasks of the array; " + how);
  return {scheduler, static_cast<int>(k), static_cast<int>(n)};
}

ArrayTask slurm(const Variables& v, std::optional<int> count) {
  const std::string how = "submit sbatch --array=0-N (an arithmetic range; a step is fine), or give --shard K/N";
  const long id = *v.number("SLURM_ARRAY_TASK_ID", true, how), min = *v.number("SLURM_ARRAY_TASK_MIN", true, how),
             max = *v.number("SLURM_ARRAY_TASK_MAX", true, how), tasks = *v.number("SLURM_ARRAY_TASK_COUNT", true, how);
  const long step = v.number("SLURM_ARRAY_TASK_STEP", false, how).value_or(1);
  if (step < 1 || max < min || (max - min) % step != 0 || (max - min) / step + 1 != tasks)
    fail("the job array is not one arithmetic range (SLURM_ARRAY_TASK_MIN " + std::to_string(min) + ", MAX " +
         std::to_string(max) + ", STEP " + std::to_string(step) + ", COUNT " + std::to_string(tasks) +
         ": an index list such as --array=1,5,7); " + how);
  return finish("slurm", "SLURM_ARRAY_TASK_ID", id, min, step, tasks, count, how);
}

// An array whose indices are 0 .. N-1 and whose size the user gives (--shard auto/N).
ArrayTask zero_based(const Variables& v, const std::string& name, const char* index, std::optional<int> count,
                     const std::string& how) {
  return finish(name, index, *v.number(index, true, how), 0, 1, std::nullopt, count, how);
}

ArrayTask lsf(const Variables& v, std::optional<int> count) {
  const std::string how = "submit bsub -J \"name[1-N]\" (a range, a step is fine), or give --shard K/N";
  const long index = *v.number("LSB_JOBINDEX", true, how);
  if (index == 0) fail("LSB_JOBINDEX is 0: this LSF job is not an array task; " + how);
  const char* name = v.value("LSB_JOBNAME");
  const std::string job = name ? name : "";
  const auto open = job.rfind('['), close = job.find(']', open == std::string::npos ? 0 : open);
  if (open == std::string::npos || close == std::string::npos)
    fail("LSB_JOBNAME = \"" + job.substr(0, 80) + "\" holds no [first-last] range of the array; " + how);
  const std::string range = job.substr(open + 1, close - open - 1);
  if (range.find(',') != std::string::npos)
    fail("the array " + job.substr(0, 80) + " is not one arithmetic range (an index list); " + how);
  long first = 0, last = 0, step = 1;
  try {
    std::size_t at = 0;
    first = std::stol(range, &at);
    last = first;
    if (at < range.size() && range[at] == '-') {
      std::size_t more = 0;
      last = std::stol(range.substr(at + 1), &more);
      at += 1 + more;
    }
    if (at < range.size() && range[at] == ':') step = std::stol(range.substr(at + 1));
  } catch (const std::exception&) {
    fail("LSB_JOBNAME = \"" + job.substr(0, 80) + "\": its range [" + range + "] is not first-last[:step]; " + how);
  }
  if (const auto s = v.number("LSB_JOBINDEX_STEP", false, how); s && *s != step)
    fail("LSB_JOBINDEX_STEP = " + std::to_string(*s) + " disagrees with the step " + std::to_string(step) + " of " +
         job.substr(0, 80));
  if (const auto e = v.number("LSB_JOBINDEX_END", false, how)) last = std::min(last, *e);
  if (step < 1 || last < first) fail("the array " + job.substr(0, 80) + " has no tasks; " + how);
  return finish("lsf", "LSB_JOBINDEX", index, first, step, (last - first) / step + 1, count, how);
}

ArrayTask sge(const Variables& v, std::optional<int> count) {
  const std::string how = "submit qsub -t 1-N (a range, a step is fine), or give --shard K/N";
  for (const char* name : {"SGE_TASK_ID", "SGE_TASK_FIRST", "SGE_TASK_LAST", "SGE_TASK_STEPSIZE"})
    if (const char* value = v.value(name); value && std::string(value) == "undefined")
      fail(std::string(name) + " is \"undefined\": this Grid Engine job is not an array task; " + how);
  const long id = *v.number("SGE_TASK_ID", true, how), first = *v.number("SGE_TASK_FIRST", true, how),
             last = *v.number("SGE_TASK_LAST", true, how), step = *v.number("SGE_TASK_STEPSIZE", true, how);
  if (step < 1 || last < first)
    fail("the task range " + std::to_string(first) + "-" + std::to_string(last) + ":" + std::to_string(step) +
         " has no tasks; " + how);
  return finish("sge", "SGE_TASK_ID", id, first, step, (last - first) / step + 1, count, how);
}

ArrayTask aws_batch(const Variables& v, std::optional<int> count) {
  const std::string how = "submit an array job (arrayProperties size N), or give --shard K/N";
  return finish("aws-batch", "AWS_BATCH_JOB_ARRAY_INDEX", *v.number("AWS_BATCH_JOB_ARRAY_INDEX", true, how), 0, 1,
                *v.number("AWS_BATCH_JOB_ARRAY_SIZE", true, how), count, how);
}

}  // namespace

const std::vector<ArrayScheduler>& array_schedulers() {
  static const std::vector<ArrayScheduler> s = {
      {"slurm", "Slurm", "SLURM_ARRAY_TASK_ID"},
      {"pbs", "PBS Pro / OpenPBS", "PBS_ARRAY_INDEX"},
      {"torque", "Torque", "PBS_ARRAYID"},
      {"lsf", "LSF", "LSB_JOBINDEX"},
      {"sge", "Grid Engine", "SGE_TASK_ID"},
      {"kubernetes", "Kubernetes Indexed Job", "JOB_COMPLETION_INDEX"},
      {"aws-batch", "AWS Batch", "AWS_BATCH_JOB_ARRAY_INDEX"},
      {"flux", "Flux", "FLUX_JOB_CC"},
  };
  return s;
}

ArrayTask array_task(const Environment& env, std::optional<int> count, const std::string& scheduler) {
  const Variables v{env};
  const ArrayScheduler* chosen = nullptr;
  std::string names, indices, present;
  for (const ArrayScheduler& s : array_schedulers()) {
    names += (names.empty() ? "" : ", ") + s.name;
    indices += (indices.empty() ? "" : ", ") + s.index;
    if (!scheduler.empty() && s.name == scheduler) chosen = &s;
    if (v.value(s.index.c_str())) present += (present.empty() ? "" : ", ") + s.index + " (" + s.label + ")";
  }
  if (!scheduler.empty() && !chosen)
    throw InputError("--scheduler: must be one of " + names + " (got " + scheduler + ")");
  if (!chosen) {
    for (const ArrayScheduler& s : array_schedulers())
      if (v.value(s.index.c_str())) {
        if (chosen)
          fail("the variables of more than one scheduler are set: " + present +
               "; name the one that runs this task with --scheduler");
        chosen = &s;
      }
    if (!chosen)
      fail("no job array task: none of " + indices + " is set; run it as a task of a job array, or give --shard K/N");
  } else if (!v.value(chosen->index.c_str())) {
    fail(chosen->index + " is not set: this is not a " + chosen->label + " array task (--scheduler " + chosen->name +
         ")");
  }
  const std::string& n = chosen->name;
  if (n == "slurm") return slurm(v, count);
  if (n == "pbs") return zero_based(v, n, "PBS_ARRAY_INDEX", count, "submit qsub -J 0-(N-1) and give --shard auto/N");
  if (n == "torque") return zero_based(v, n, "PBS_ARRAYID", count, "submit qsub -t 0-(N-1) and give --shard auto/N");
  if (n == "lsf") return lsf(v, count);
  if (n == "sge") return sge(v, count);
  if (n == "kubernetes")
    return zero_based(v, n, "JOB_COMPLETION_INDEX", count,
                      "an Indexed Job of N completions (completionMode: Indexed) with --shard auto/N");
  if (n == "aws-batch") return aws_batch(v, count);
  return zero_based(v, n, "FLUX_JOB_CC", count, "submit flux submit --cc=0-(N-1) and give --shard auto/N");
}

}  // namespace sdem
