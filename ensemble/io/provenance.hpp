#pragma once
/// Which build, on which machine, by which command: the provenance `sdem --version` prints and
/// every database keeps in its `runs` table (docs/DATABASE.md).
#include <string>

namespace sdem {

/// The build: version, git commit (with "-dirty" when the tracked files differed from it at build
/// time; "unknown" outside a git checkout), compiler and the flags the results depend on.
struct BuildInfo {
  std::string version;  ///< project version, e.g. "0.1.0"
  std::string commit;   ///< e.g. "39b447d95764" or "39b447d95764-dirty"
  std::string build;    ///< compiler, build type, flags, native/simd256/sanitize options
};
const BuildInfo& build_info();
/// One line: "sdem 0.1.0, commit 39b447d95764, GNU 12.2.0 Release [...] native=ON ...".
std::string version_line();

/// The machine a run ran on.
struct MachineInfo {
  std::string host;  ///< gethostname
  std::string cpu;   ///< "model name" of /proc/cpuinfo ("unknown" where there is none)
  int cores = 0;     ///< hardware threads this process may use
};
MachineInfo this_machine();

/// The CPUs this process may use: its affinity mask (taskset, Slurm's cgroup), at least 1.
int usable_cores();
/// The threads of `option` (e.g. "--threads") that `who` (e.g. "sdem run") uses: negative is
/// refused (InputError); 0 means all usable_cores(); more than usable_cores() is capped at it, with
/// a warning on stderr that names both (docs/RELIABILITY.md).
int usable_threads(int requested, const std::string& option, const std::string& who);

/// The command line as a shell would re-run it: arguments with spaces or shell characters quoted
/// with '...'.
std::string command_line(int argc, const char* const* argv);

/// Now, UTC, ISO 8601 to the second: "2026-12-16T18:00:00Z".
std::string now_utc();

}  // namespace sdem
