#include "ensemble/io/provenance.hpp"

#include "engine/core/error.hpp"

#include <cstdio>
#include <ctime>
#include <fstream>
#include <thread>

#include <sched.h>
#include <unistd.h>

namespace sdem {

extern const char* const kGitCommit;  // generated at build time (scripts/git-commit.cmake)

const BuildInfo& build_info() {
  static const BuildInfo info{SDEM_VERSION, kGitCommit, SDEM_BUILD_ID};
  return info;
}

std::string version_line() {
  const BuildInfo& b = build_info();
  std::string build = b.build;  // "[ -O3 ...]" when CMAKE_CXX_FLAGS is empty: no space after '['
  for (auto at = build.find("[ "); at != std::string::npos; at = build.find("[ ")) build.erase(at + 1, 1);
  return "sdem " + b.version + ", commit " + b.commit + ", " + build;
}

MachineInfo this_machine() {
  MachineInfo m;
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) == 0) m.host = host;
  if (m.host.empty()) m.host = "unknown";
  m.cpu = "unknown";
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const auto start = line.find_first_not_of(" \t", colon + 1);
    if (start != std::string::npos) m.cpu = line.substr(start);
    break;
  }
  m.cores = usable_cores();
  return m;
}

int usable_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  const int n = ::sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set)
                                                              : static_cast<int>(std::thread::hardware_concurrency());
  return n > 0 ? n : 1;
}

int usable_threads(int requested, const std::string& option, const std::string& who) {
  if (requested < 0)
    throw InputError(option + ": must be >= 0 (0 = all the CPUs this process may use; got " +
                     std::to_string(requested) + ")");
  const int cores = usable_cores();
  if (requested == 0) return cores;
  if (requested > cores) {
    std::fprintf(stderr,
                 "%s: warning: %s %d is more than the %d CPU(s) this process may use (its affinity mask); using %d\n",
                 who.c_str(), option.c_str(), requested, cores, cores);
    return cores;
  }
  return requested;
}

std::string command_line(int argc, const char* const* argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i] ? argv[i] : "";
    if (i > 0) out += ' ';
    const bool plain = !a.empty() && a.find_first_not_of(
                                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                         "0123456789-_./=:,+@%") == std::string::npos;
    if (plain) {
      out += a;
      continue;
    }
    out += '\'';
    for (char c : a) {
      if (c == '\'')
        out += "'\\''";
      else
        out += c;
    }
    out += '\'';
  }
  return out;
}

std::string now_utc() {
  std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace sdem
