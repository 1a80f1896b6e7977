// Fuzzer of the command line: random argument vectors built from the commands' own option lists
// (CLI11's description of the app `sdem` parses), with values that are valid, out of range,
// missing, repeated, very long or not UTF-8, run in process in a private working directory on the
// test studies and a database. Each must end with exit 0, 1 or 2 — with a message when not
// 0, never a library's raw exception text — never a crash, a hang (a per-case alarm) or, in the
// sanitizer build, a report. The commands
// whose work grows without bound with a valid option (bench, demo, gw, gw-table: the number of
// spheres, steps or grid cells is theirs to choose) are fuzzed with out-of-range values only.
//   sdem_fuzz_cli [cases = 2000] [seed = 1]
#include "engine/core/error.hpp"
#include "ensemble/cli/app.hpp"
#include "ensemble/io/random_stream.hpp"
#include "ensemble/scheduler/scheduler.hpp"
#include "tests/fuzz/fuzz_support.hpp"

#include <CLI/CLI.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace sdem;
using fuzz::read_bytes;
using fuzz::Rng;
using fuzz::run_cli;
namespace fs = std::filesystem;

namespace {

struct Option {
  std::string name;     // "--x", or a positional's name (no dashes)
  bool valued = false;  // takes a value
  bool required = false;
  bool many = false;          // takes several values
  std::string default_value;  // as declared ("" when none)
};

struct Command {
  std::string name;
  std::vector<Option> options;
  bool bounded = true;  // valid values cannot make it run long
};

// The commands and their options, as the app declares them.
std::vector<Command> commands_of_app() {
  CLI::App app;
  cli::CommandContext ctx;
  cli::add_commands(app, ctx);
  std::vector<Command> out;
  for (CLI::App* sub : app.get_subcommands({})) {
    Command c;
    c.name = sub->get_name();
    c.bounded = c.name != "bench" && c.name != "demo" && c.name != "gw" && c.name != "gw-table";
    for (const CLI::Option* o : sub->get_options({})) {
      if (o->get_name() == "--help") continue;
      const auto& longs = o->get_lnames();
      Option opt;
      opt.name = longs.empty() ? o->get_name() : "--" + longs.front();
      opt.valued = o->get_items_expected_max() > 0;
      opt.required = o->get_required();
      opt.many = o->get_items_expected_max() > 1;
      opt.default_value = o->get_default_str();
      c.options.push_back(std::move(opt));
    }
    out.push_back(std::move(c));
  }
  return out;
}

bool is_path(const std::string& option) {
  for (const char* p : {"--db", "STUDY", "OUT", "IN", "--out", "--csv", "--against", "--packing", "--write-packing"})
    if (option == p) return true;
  return false;
}

// The paths of the private directory a case may name.
struct Files {
  std::string study;  // the quick study, cheap to run afresh
  std::string tiny;   // the tiny study, whose database db is
  std::string db;     // a copy of the tiny study's database, fresh for each case
};

// A value a user could mean: the case's files, a name the command knows, the declared default.
std::string sensible_value(const Command& cmd, const Option& o, Rng& r, const Files& f) {
  const std::string& n = o.name;
  if (n == "STUDY") return r.below(4) ? f.study : (r.below(2) ? f.tiny : f.db);
  if (n == "--db" || n == "--against" || n == "IN") return r.below(8) ? f.db : f.study;
  if (n == "OUT") return r.below(2) ? "merged.db" : f.db;
  if (n == "--out") return cmd.name == "plot" ? "plot.png" : "report.html";
  if (n == "--csv") return "records.csv";
  if (n == "--quantity") {
    const char* q[] = {"porosity", "mean_stress", "axial_stress", "case_III_share", "coordination", "no_such"};
    return q[r.below(6)];
  }
  if (n == "--kind") {
    const char* k[] = {"mean", "prediction", "simultaneous", "conformal"};
    return k[r.below(4)];
  }
  if (n == "--format") {
    const char* k[] = {"table", "csv", "json"};
    return k[r.below(3)];
  }
  if (n == "--case" || n == "--stage" || n == "--replicate" || n == "--baseline") return std::to_string(r.below(3));
  if (n == "--shard") {
    const char* k[] = {"1/2", "2/2", "3/2", "0/0", "auto", "auto/3"};
    return k[r.below(6)];
  }
  if (n == "--scheduler") {
    const char* k[] = {"slurm", "sge", "lsf", "flux", "moab"};
    return k[r.below(5)];
  }
  if (n == "--threads") return std::to_string(r.below(3));
  if (!o.default_value.empty() && r.below(3)) return o.default_value;
  const char* small[] = {"0", "1", "2", "0.5", "0.05"};
  return small[r.below(5)];
}

// Something hostile: out of range, not a number, empty, very long, not UTF-8, a FIFO, a directory.
// A path for a command without bounds is one no command can write or read, as a file or as a
// directory (demo's --out), even as root.
std::string hostile_value(Rng& r, bool unwritable_path = false) {
  if (unwritable_path) {
    const char* bad[] = {"", "fifo", "fifo/below", "tiny.json/below"};
    return bad[r.below(4)];
  }
  switch (r.below(10)) {
    case 0:
      return "-1";
    case 1:
      return "1e308";
    case 2:
      return "nan";
    case 3:
      return "";
    case 4:
      return std::string(100000, 'x');
    case 5:
      return "\xff\xfe\xc3\x28";
    case 6:
      return "fifo";  // a named pipe of the private directory, never a device of the system (root)
    case 7:
      return "-0.5";
    case 8:
      return "/";
    default:
      return "missing/nowhere.db";
  }
}

// One argument vector: the command's required options with sensible values, some others, and a
// few of all of them made hostile, dropped, left without a value or repeated. A command without
// bounds always gets one hostile value, for it to end soon.
std::vector<std::string> arguments_for(const Command& cmd, Rng& r, const Files& f) {
  std::vector<const Option*> chosen;
  for (const Option& o : cmd.options)
    if (o.required && r.below(12)) chosen.push_back(&o);
  const std::size_t extra = r.below(4);
  for (std::size_t k = 0; k < extra && !cmd.options.empty(); ++k) {
    const Option& o = cmd.options[r.below(cmd.options.size())];
    if (std::find(chosen.begin(), chosen.end(), &o) == chosen.end() || r.below(10) == 0) chosen.push_back(&o);
  }
  std::size_t forced_hostile = chosen.size();  // none
  if (!cmd.bounded) {
    std::vector<std::size_t> valued;
    for (std::size_t k = 0; k < chosen.size(); ++k)
      if (chosen[k]->valued) valued.push_back(k);
    if (valued.empty())
      for (const Option& o : cmd.options)
        if (o.valued) {
          chosen.push_back(&o);
          valued.push_back(chosen.size() - 1);
          break;
        }
    if (!valued.empty()) forced_hostile = valued[r.below(valued.size())];
  }
  std::vector<std::string> args = {cmd.name};
  for (std::size_t k = 0; k < chosen.size(); ++k) {
    const Option& o = *chosen[k];
    const bool positional = o.name.rfind("--", 0) != 0;
    if (!positional) args.push_back(o.name);
    if (!o.valued) continue;
    if (k != forced_hostile && r.below(16) == 0) continue;  // a value missing
    const bool hostile =
        k == forced_hostile || (cmd.bounded ? r.below(4) == 0 : r.below(2) == 0) || (!cmd.bounded && is_path(o.name));
    const std::size_t values = o.many ? 1 + r.below(3) : 1;
    for (std::size_t v = 0; v < values; ++v)
      args.push_back(hostile ? hostile_value(r, !cmd.bounded && is_path(o.name)) : sensible_value(cmd, o, r, f));
  }
  if (r.below(20) == 0) args.push_back("--no-such-option");
  return args;
}

}  // namespace

int main(int argc, char** argv) {
  const int cases = argc > 1 ? std::atoi(argv[1]) : 2000;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 1u;
  const bool verbose = std::getenv("SDEM_FUZZ_VERBOSE") != nullptr;  // each case, its exit and first line
  const fs::path dir = fs::temp_directory_path() / ("sdem_fuzz_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "bin");
  {  // gnuplot stubbed: an empty drawing where the script first sets its output, for the commands to
     // go on; shell builtins only (one process per plot: a report draws dozens). The private
     // directory's paths hold no quote, so gnuplot's '' escape needs no undoing.
    std::ofstream(dir / "bin" / "gnuplot")
        << "#!/bin/sh\nwhile IFS= read -r line; do\n  case \"$line\" in\n    \"set output '\"*)\n"
           "      out=${line#set output \\'}; out=${out%\\'}; echo '<svg></svg>' > \"$out\"; exit 0 ;;\n"
           "  esac\ndone < \"$1\"\nexit 0\n";
  }
  fs::permissions(dir / "bin" / "gnuplot", fs::perms::owner_all);
  const std::string path_env = (dir / "bin").string() + ":" + (std::getenv("PATH") ? std::getenv("PATH") : "");
  ::setenv("PATH", path_env.c_str(), 1);
  fs::current_path(dir);
  ::mkfifo("fifo", 0600);
  // The tiny study's database (a copy per case), and the quick study that `run` may start afresh.
  const std::string study = (dir / "tiny.json").string(), base = (dir / "base.db").string();
  const std::string quick = (dir / "quick.json").string();
  fs::copy_file(SDEM_SOURCE_DIR "/tests/data/studies/tiny.json", study);
  fs::copy_file(SDEM_SOURCE_DIR "/tests/data/studies/quick.json", quick);
  {
    EnsembleOptions o;
    o.study = study;
    o.database = base;
    o.threads = 1;
    o.quiet = true;
    run_ensemble(o);
  }
  const std::vector<Command> commands = commands_of_app();
  fuzz::CaseAlarm alarm("fuzz_cli", 60);  // generous: the sanitizer build is slow
  const std::string out_path = (dir / "out.txt").string();
  const int saved_out = ::dup(1), saved_err = ::dup(2);
  alarm.report_to(saved_err);
  int findings = 0, counts[4] = {0, 0, 0, 0};
  std::map<std::string, double> seconds;  // where the fuzzer's time goes, by command
  std::map<std::string, int> runs;
  Rng r{RandomStream(seed, 0, 0, StreamId::velocities)};
  for (int c = 0; c < cases; ++c) {
    const std::string db = (dir / "case.db").string();
    for (const char* s : {"", "-wal", "-shm", "-journal", ".lock", ".out", ".out.lock"}) fs::remove(db + s);
    fs::copy_file(base, db);
    const Command& cmd = commands[r.below(commands.size())];
    const std::vector<std::string> args = arguments_for(cmd, r, Files{quick, study, db});
    {  // what runs now, for a crash to be traced (the directory stays after one)
      std::string line = "case " + std::to_string(c) + ":";
      for (const std::string& a : args) line += " [" + a.substr(0, 200) + "]";
      std::ofstream(dir / "last.txt") << line << '\n';
    }
    std::fflush(stdout);
    std::fflush(stderr);
    const int fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::close(fd);
    alarm.start(static_cast<int>(c));
    const auto t0 = std::chrono::steady_clock::now();
    const int code = run_cli(args);
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    seconds[cmd.name] += took;
    ++runs[cmd.name];
    alarm.stop();
    std::cout.flush();
    std::fflush(stdout);
    std::fflush(stderr);
    ::dup2(saved_out, 1);
    ::dup2(saved_err, 2);
    const std::string said = read_bytes(out_path);
    // A library's own exception text ("filesystem error: ...") is a bad input not turned into a
    // message that names the option (or a failure reported as one).
    const bool raw = said.find("filesystem error") != std::string::npos;
    if (code < 0 || code > 2 || (code != 0 && said.empty()) || raw) {
      ++findings;
      std::fprintf(stderr, "fuzz_cli: FINDING case %d (%s): exit %d%s\n%s\n", c, read_bytes(dir / "last.txt").c_str(),
                   code, said.empty() ? ", no message" : "", said.substr(0, 2000).c_str());
    }
    ++counts[std::clamp(code, 0, 3)];
    if (verbose)
      std::fprintf(stderr, "%s  -> exit %d in %.2f s: %s\n", read_bytes(dir / "last.txt").c_str(), code, took,
                   said.substr(0, said.find('\n')).substr(0, 160).c_str());
  }
  fs::current_path(fs::temp_directory_path());
  fs::remove_all(dir);
  for (const auto& [name, s] : seconds) std::printf("fuzz_cli: %-12s %4d cases %7.2f s\n", name.c_str(), runs[name], s);
  std::printf("fuzz_cli: %d cases (seed %u): exit 0 %d, exit 1 %d, exit 2 %d; %d finding(s)\n", cases, seed, counts[0],
              counts[1], counts[2], findings);
  return findings == 0 ? 0 : 1;
}
