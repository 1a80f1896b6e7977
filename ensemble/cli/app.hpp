#pragma once
/// The `sdem` command line. Exit codes: 0 ok, 1 runtime failure, 2 bad input, 3 interrupted by
/// SIGTERM/SIGINT with checkpoints written: run again to resume (docs in README).

#include "engine/core/error.hpp"

#include <string>
#include <utility>

namespace sdem::cli {

// The exit codes kExitOk, kExitFailure, kExitBadInput, kExitInterrupted: engine/core/error.hpp.

int run(int argc, char** argv);

/// An output file's path before any work: not a directory, its directory exists and is
/// writable; InputError naming `option` otherwise.
void check_output_path(const std::string& path, const std::string& option);
/// `--shard K/N`, strictly: whole decimal numbers, 0 <= K < N <= 1e6; InputError otherwise.
/// `--shard auto`: K = SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN, N = SLURM_ARRAY_TASK_COUNT;
/// InputError for a missing variable, a step other than 1 or a non-contiguous array.
std::pair<int, int> parse_shard(const std::string& text);

}  // namespace sdem::cli
