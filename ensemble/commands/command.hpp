#pragma once
/// The commands of `sdem`, one file each (ensemble/commands/NAME.cpp): each adds its subcommand,
/// options and action to the app. The app (ensemble/cli/app.cpp) only adds them, parses, and maps
/// an error to its exit code (engine/core/error.hpp).
#include "engine/core/error.hpp"

#include <CLI/CLI.hpp>

#include <string>
#include <utility>

namespace sdem::cli {

/// What the commands share: the process's command line, and the exit status the command that ran
/// sets (kExitOk unless it says otherwise).
struct CommandContext {
  int argc = 0;
  char** argv = nullptr;
  int exit_status = kExitOk;
};

void add_run_command(CLI::App& app, CommandContext& ctx);          // commands/run.cpp
void add_validate_command(CLI::App& app, CommandContext& ctx);     // commands/validate.cpp
void add_summary_command(CLI::App& app, CommandContext& ctx);      // commands/summary.cpp
void add_bands_command(CLI::App& app, CommandContext& ctx);        // commands/bands.cpp
void add_plot_command(CLI::App& app, CommandContext& ctx);         // commands/plot.cpp
void add_compare_command(CLI::App& app, CommandContext& ctx);      // commands/compare.cpp
void add_equivalence_command(CLI::App& app, CommandContext& ctx);  // commands/equivalence.cpp
void add_plan_command(CLI::App& app, CommandContext& ctx);         // commands/plan.cpp
void add_trend_command(CLI::App& app, CommandContext& ctx);        // commands/trend.cpp
void add_export_command(CLI::App& app, CommandContext& ctx);       // commands/export.cpp
void add_report_command(CLI::App& app, CommandContext& ctx);       // commands/report.cpp
void add_merge_command(CLI::App& app, CommandContext& ctx);        // commands/merge.cpp
void add_gw_commands(CLI::App& app, CommandContext& ctx);          // commands/gw.cpp: gw, gw-table
void add_law_command(CLI::App& app, CommandContext& ctx);          // commands/law.cpp
void add_bench_command(CLI::App& app, CommandContext& ctx);        // commands/bench.cpp
void add_demo_command(CLI::App& app, CommandContext& ctx);         // commands/demo.cpp

/// For an unsigned option: a negative value is refused with this message before CLI11 converts
/// it (which would wrap it to a huge count).
inline CLI::Validator non_negative() {
  return CLI::Validator(
      [](std::string& v) {
        return v.find('-') != std::string::npos ? std::string("must be a whole number >= 0 (got ") + v + ")"
                                                : std::string();
      },
      "N >= 0", "non-negative");
}

/// An output file's path before any work: not a directory, its directory exists and is
/// writable; InputError naming `option` otherwise.
void check_output_path(const std::string& path, const std::string& option);
/// An output directory made (with its parents) before any work; InputError naming `option` when
/// it cannot be (a file in the way, a name too long, no permission).
void make_output_directory(const std::string& path, const std::string& option);
/// `--shard K/N`, strictly: whole decimal numbers, 0 <= K < N <= 1e6; InputError otherwise.
/// `--shard auto` or `auto/N`: K and N of the job array task from its scheduler's variables
/// (ensemble/io/array_task.hpp; `scheduler` names it when two schedulers' variables are set).
std::pair<int, int> parse_shard(const std::string& text, const std::string& scheduler = "");

}  // namespace sdem::cli
