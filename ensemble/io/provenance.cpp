#include "ensemble/io/provenance.hpp"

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
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0)
    m.cores = CPU_COUNT(&set);
  else
    m.cores = static_cast<int>(std::thread::hardware_concurrency());
  return m;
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
