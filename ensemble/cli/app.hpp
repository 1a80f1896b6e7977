#pragma once
/// The `sdem` command line. Exit codes: 0 ok, 1 runtime failure, 2 bad input, 3 interrupted by
/// SIGTERM/SIGINT with checkpoints written: run again to resume (docs in README).

#include <string>
#include <utility>

namespace sdem::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitInterrupted = 3;

int run(int argc, char** argv);

/// An output file's path before any work: not a directory, its directory exists and is
/// writable; InputError naming `option` otherwise.
void check_output_path(const std::string& path, const std::string& option);
/// `--shard K/N`, strictly: whole decimal numbers, 0 <= K < N <= 1e6; InputError otherwise.
std::pair<int, int> parse_shard(const std::string& text);

}  // namespace sdem::cli
