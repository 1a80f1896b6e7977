#pragma once
/// The `sdem` command line. Exit codes: 0 ok, 1 runtime failure, 2 bad input (docs in README).

namespace sdem::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

int run(int argc, char** argv);

}  // namespace sdem::cli
