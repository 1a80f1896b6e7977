// Fuzzer of the command line: random argument vectors built from the commands' own option lists
// (CLI11's description of the app `sdem` parses), with values that are valid, out of range,
// missing, repeated, very long or not UTF-8, run in process in a private working directory on the
// tiny test study and its database. Each must end with exit 0, 1 or 2 — with a message when not
// 0 — never a crash, a hang (a per-case alarm) or, in the sanitizer build, a report. The commands
// whose work grows without bound with a valid option (bench, demo, gw, gw-table: the number of
// spheres, steps or grid cells is theirs to choose) are fuzzed with out-of-range values only.
//   sdem_fuzz_cli [cases = 2000] [seed = 1]
#include "engine/core/error.hpp"
#include "ensemble/cli/app.hpp"
#include "ensemble/realisation/random_stream.hpp"
#include "ensemble/scheduler/scheduler.hpp"

#include <CLI/CLI.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using namespace sdem;
namespace fs = std::filesystem;

namespace {

constexpr unsigned kSecondsPerCase = 60;
volatile std::sig_atomic_t g_case = -1;

void on_alarm(int) {
  char msg[96];
  const int n = std::snprintf(msg, sizeof msg, "fuzz_cli: case %d did not finish in %u s (a hang)\n",
                              static_cast<int>(g_case), kSecondsPerCase);
  if (n > 0) (void)!::write(2, msg, static_cast<std::size_t>(n));
  std::_Exit(3);
}

struct Rng {
  RandomStream s;
  std::size_t below(std::size_t n) { return n ? static_cast<std::size_t>(s.bits() % n) : 0; }
};

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Command {
  std::string name;
  std::vector<std::string> options;  // "--x" names; positionals by their name (no dashes)
  bool bounded = true;               // valid values cannot make it run long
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
      c.options.push_back(longs.empty() ? o->get_name() : "--" + longs.front());
    }
    out.push_back(std::move(c));
  }
  return out;
}

// A value for `option`: something sensible for its kind of argument, or something hostile.
std::string value_for(const std::string& option, bool bounded, Rng& r, const std::string& study,
                      const std::string& db) {
  const bool path = option == "--db" || option == "STUDY" || option == "OUT" || option == "IN" || option == "--out" ||
                    option == "--csv" || option == "--against" || option == "--packing" || option == "--write-packing";
  if (path && !bounded) {  // no file a command without bounds could run to completion on
    const char* bad[] = {"", "/", "missing/nowhere.db", "fifo"};
    return bad[r.below(4)];
  }
  const std::size_t pick = r.below(bounded ? 14 : 9);
  switch (pick) {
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
    case 9:
      return path ? (option == "STUDY" ? study : db) : "0";
    case 10:
      return path ? db + ".out" : "1";
    case 11:
      return path ? study : "2";
    case 12:
      return path ? "missing/nowhere.db" : "0.5";
    default:
      return path ? db : "3";
  }
}

int run_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "sdem");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return cli::run(static_cast<int>(args.size()), argv.data());
}

}  // namespace

int main(int argc, char** argv) {
  const int cases = argc > 1 ? std::atoi(argv[1]) : 2000;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 1u;
  const fs::path dir = fs::temp_directory_path() / ("sdem_fuzz_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "bin");
  { std::ofstream(dir / "bin" / "gnuplot") << "#!/bin/sh\nexit 0\n"; }
  fs::permissions(dir / "bin" / "gnuplot", fs::perms::owner_all);
  const std::string path_env = (dir / "bin").string() + ":" + (std::getenv("PATH") ? std::getenv("PATH") : "");
  ::setenv("PATH", path_env.c_str(), 1);
  fs::current_path(dir);
  ::mkfifo("fifo", 0600);
  // The tiny study, and its database (a copy per case).
  const std::string study = (dir / "tiny.json").string(), base = (dir / "base.db").string();
  fs::copy_file(SDEM_SOURCE_DIR "/tests/data/studies/tiny.json", study);
  {
    EnsembleOptions o;
    o.study = study;
    o.database = base;
    o.threads = 1;
    o.quiet = true;
    run_ensemble(o);
  }
  const std::vector<Command> commands = commands_of_app();
  std::signal(SIGALRM, on_alarm);
  const std::string out_path = (dir / "out.txt").string();
  const int saved_out = ::dup(1), saved_err = ::dup(2);
  int findings = 0, counts[4] = {0, 0, 0, 0};
  Rng r{RandomStream(seed, 0, 0, StreamId::velocities)};
  for (int c = 0; c < cases; ++c) {
    g_case = c;
    const std::string db = (dir / "case.db").string();
    for (const char* s : {"", "-wal", "-shm", "-journal", ".lock", ".out", ".out.lock"}) fs::remove(db + s);
    fs::copy_file(base, db);
    const Command& cmd = commands[r.below(commands.size())];
    std::vector<std::string> args = {cmd.name};
    const std::size_t n = r.below(5);
    for (std::size_t k = 0; k < n && !cmd.options.empty(); ++k) {
      const std::string& o = cmd.options[r.below(cmd.options.size())];
      const bool positional = o.rfind("--", 0) != 0;
      if (!positional) args.push_back(o);
      if (r.below(8) == 0 && !positional) continue;  // a value missing (or a flag)
      args.push_back(value_for(o, cmd.bounded, r, study, db));
      if (r.below(10) == 0) args.insert(args.end(), {o, args.back()});  // repeated
    }
    if (r.below(20) == 0) args.push_back("--no-such-option");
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
    ::alarm(kSecondsPerCase);
    const int code = run_cli(args);
    ::alarm(0);
    std::cout.flush();
    std::fflush(stdout);
    std::fflush(stderr);
    ::dup2(saved_out, 1);
    ::dup2(saved_err, 2);
    const std::string said = read_bytes(out_path);
    if (code < 0 || code > 2 || (code != 0 && said.empty())) {
      ++findings;
      std::fprintf(stderr, "fuzz_cli: FINDING case %d (%s): exit %d%s\n%s\n", c, read_bytes(dir / "last.txt").c_str(),
                   code, said.empty() ? ", no message" : "", said.substr(0, 2000).c_str());
    }
    ++counts[std::clamp(code, 0, 3)];
  }
  fs::current_path(fs::temp_directory_path());
  fs::remove_all(dir);
  std::printf("fuzz_cli: %d cases (seed %u): exit 0 %d, exit 1 %d, exit 2 %d; %d finding(s)\n", cases, seed, counts[0],
              counts[1], counts[2], findings);
  return findings == 0 ? 0 : 1;
}
