#pragma once
/// `--shard auto`: a job array task's shard K of N from its scheduler's environment
/// (docs/CLUSTER.md, "A job array: --shard auto"). Every scheduler is normalised to
/// K = (index - first) / step, N = the tasks of the array; an index list that is not one
/// arithmetic range is refused, as is a task that is not part of an array.
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace sdem {

/// A scheduler `--shard auto` knows: its `--scheduler` name and the variable whose presence says
/// the process runs under it.
struct ArrayScheduler {
  std::string name;   ///< slurm, pbs, torque, lsf, sge, kubernetes, aws-batch, flux
  std::string label;  ///< "Slurm", "PBS Pro / OpenPBS", ...
  std::string index;  ///< the task-index variable, e.g. SLURM_ARRAY_TASK_ID
};
const std::vector<ArrayScheduler>& array_schedulers();

struct ArrayTask {
  std::string scheduler;  ///< its name
  int k = 0, n = 1;
};

/// The environment as a lookup: the variable's value, or nullptr when it is not set.
using Environment = std::function<const char*(const char*)>;

/// K and N of this array task. `count`: N as the user gave it (`--shard auto/N`), needed where the
/// scheduler does not expose it (PBS, Torque, Kubernetes, Flux: their indices must be 0 .. N-1) and
/// checked against it where it does. `scheduler`: one of array_schedulers() by name, needed
/// when the variables of two are set; empty: the one whose index variable is set. InputError with
/// the variable, its value and the fix otherwise.
ArrayTask array_task(const Environment& env, std::optional<int> count = std::nullopt,
                     const std::string& scheduler = "");

}  // namespace sdem
