#pragma once
// Running the sdem binary from a test: exit code and output (stderr merged into stdout).
#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

namespace sdem::test {

/// The marker CTest's SKIP_REGULAR_EXPRESSION looks for (CMakeLists.txt): a test that cannot run
/// here calls skip(why) and returns, and CTest counts it as skipped, never as passed (Catch2 v2
/// has no SKIP(), and its exit code counts only failed assertions).
inline constexpr const char* kSkipMarker = "SDEM-TEST-SKIPPED";
inline void skip(const std::string& why) {
  std::printf("%s: %s\n", kSkipMarker, why.c_str());
  std::fflush(stdout);
}

/// An empty directory of this test process's own, temp/sdem_<group>_<pid>/<name>: two suites run
/// at once (a local ctest beside CI, the release and the sanitizer runs) never share a file.
inline std::string scratch_dir(const std::string& group, const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sdem_" + group + "_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

struct CliResult {
  int code;
  std::string out;
};

/// A shell command: its exit code and standard output.
inline CliResult run_shell(const std::string& cmd) {
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// The sdem binary with `args`: exit code and output (stderr merged into stdout).
inline CliResult run_sdem(const std::string& args) {
  std::string command = SDEM_BINARY " ";  // appended, not a chain of +: GCC 12's -Warray-bounds false positive
  command += args;
  command += " 2>&1";
  return run_shell(command);
}

/// The command must exit 2 (bad input) with a message containing `message`.
inline void expect_bad_input(const std::string& args, const std::string& message) {
  const CliResult r = run_sdem(args);
  INFO("sdem " << args);
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains(message));
}

}  // namespace sdem::test
