#pragma once
/// The `sdem` command line: the commands of ensemble/commands/ on one CLI11 app. Exit codes: 0 ok,
/// 1 runtime failure, 2 bad input, 3 interrupted by SIGTERM/SIGINT with checkpoints written: run
/// again to resume (engine/core/error.hpp).
#include "ensemble/commands/command.hpp"

namespace sdem::cli {

int run(int argc, char** argv);
/// Every command on `app` (what run() parses; the command-line fuzzer reads their options).
void add_commands(CLI::App& app, CommandContext& ctx);

}  // namespace sdem::cli
