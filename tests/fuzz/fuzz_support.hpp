#pragma once
// What the fuzzers (tests/fuzz) share: their random choices, whole-file reads and writes, a
// command run in process, and the per-case alarm that turns a hang into a finding.
#include "ensemble/cli/app.hpp"
#include "ensemble/io/random_stream.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace sdem::fuzz {

/// Choices from one counter-based stream: a fuzzer's run is its seed.
struct Rng {
  RandomStream s;
  std::size_t below(std::size_t n) { return n ? static_cast<std::size_t>(s.bits() % n) : 0; }
  bool chance(double p) { return s.uniform() < p; }
};

inline std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

/// `sdem ARGS...` in process: cli::run's exit code.
inline int run_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "sdem");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  return cli::run(static_cast<int>(args.size()), argv.data());
}

/// A case that runs past its seconds ends the fuzzer with exit 3 and a line naming it (written
/// to `report_fd`, the fuzzer's own stderr even while a case's output goes to a file).
class CaseAlarm {
 public:
  CaseAlarm(const char* fuzzer, unsigned seconds_per_case, int report_fd = 2) {
    fuzzer_ = fuzzer;
    seconds_ = seconds_per_case;
    fd_ = report_fd;
    std::signal(SIGALRM, on_alarm);
  }
  void report_to(int fd) { fd_ = fd; }
  void start(int case_index) {
    case_ = case_index;
    ::alarm(seconds_);
  }
  void stop() { ::alarm(0); }

 private:
  static void on_alarm(int) {
    char msg[160];
    const int n = std::snprintf(msg, sizeof msg, "%s: case %d did not finish in %u s (a hang)\n", fuzzer_,
                                static_cast<int>(case_), seconds_);
    if (n > 0) (void)!::write(fd_, msg, static_cast<std::size_t>(n));
    std::_Exit(3);
  }
  static inline const char* fuzzer_ = "fuzz";
  static inline unsigned seconds_ = 60;
  static inline volatile std::sig_atomic_t case_ = -1;
  static inline volatile std::sig_atomic_t fd_ = 2;
};

}  // namespace sdem::fuzz
