#include "ensemble/cli/app.hpp"

#include "ensemble/commands/command.hpp"
#include "ensemble/io/provenance.hpp"

#include <algorithm>
#include <iostream>

namespace sdem::cli {
namespace {

// The message of the exception being handled, on stderr in the form its kind calls for.
void print_error() {
  try {
    throw;
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.find('\n') == std::string::npos) {
      std::cerr << "sdem: error: " << what << '\n';
      return;
    }
    std::cerr << "sdem: error: " << std::count(what.begin(), what.end(), '\n') + 1 << " problems:\n  ";  // one per line
    for (char c : what) {
      std::cerr << c;
      if (c == '\n') std::cerr << "  ";
    }
    std::cerr << '\n';
  } catch (const Interrupted& e) {
    std::cerr << "sdem: interrupted: " << e.what() << '\n';
  } catch (const RunFailure& e) {
    std::cerr << "sdem: run failed: " << e.what() << '\n';
  } catch (const std::exception& e) {
    std::cerr << "sdem: failed: " << e.what() << '\n';
  }
}

}  // namespace

void add_commands(CLI::App& app, CommandContext& ctx) {
  app.require_subcommand(1);
  app.set_version_flag("--version", version_line(), "The version, git commit, compiler and build flags");
  for (const auto add :
       {add_bench_command, add_demo_command, add_law_command, add_gw_commands, add_validate_command, add_run_command,
        add_summary_command, add_bands_command, add_plot_command, add_merge_command, add_plan_command,
        add_compare_command, add_trend_command, add_export_command, add_equivalence_command, add_report_command})
    add(app, ctx);
}

int run(int argc, char** argv) {
  CLI::App app{
      "sdem: Monte Carlo stochastic-DEM ensembles of rough spheres.\n"
      "Exit codes: 0 ok, 1 runtime failure, 2 bad input, 3 interrupted (run again to resume)."};
  CommandContext ctx{argc, argv};
  add_commands(app, ctx);
  try {
    app.parse(argc, argv);  // runs the chosen command's callback
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  } catch (...) {
    print_error();
    return exit_code_of_current_exception();
  }
  return ctx.exit_status;
}

}  // namespace sdem::cli
