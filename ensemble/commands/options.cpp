// Option checks several commands share: output paths and --shard.
#include "ensemble/commands/command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace sdem::cli {
namespace {

std::pair<int, int> shard_from_slurm() {
  // A Slurm job array (sbatch --array=A-B): task K of N is SLURM_ARRAY_TASK_ID - MIN of COUNT.
  // Only contiguous arrays of step 1 map onto 0..N-1 one to one.
  const auto variable = [](const char* name) {
    const char* v = std::getenv(name);
    if (!v || !*v)
      throw InputError(std::string("--shard auto: ") + name +
                       " is not set: run it as a task of a Slurm job array (sbatch --array=0-N), or give --shard K/N");
    const std::string t = v;
    if (t.size() > 7 || !std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw InputError(std::string("--shard auto: ") + name + " = \"" + t + "\" is not a whole number");
    return std::stoi(t);
  };
  const int id = variable("SLURM_ARRAY_TASK_ID"), min = variable("SLURM_ARRAY_TASK_MIN"),
            max = variable("SLURM_ARRAY_TASK_MAX"), count = variable("SLURM_ARRAY_TASK_COUNT"),
            step = variable("SLURM_ARRAY_TASK_STEP");
  if (step != 1)
    throw InputError("--shard auto: the job array has step " + std::to_string(step) +
                     " (SLURM_ARRAY_TASK_STEP); submit --array=0-" + std::to_string(count - 1) +
                     " (step 1), or give --shard K/N");
  if (count < 1 || max - min + 1 != count || id < min || id > max)
    throw InputError("--shard auto: the job array is not one contiguous range (SLURM_ARRAY_TASK_MIN " +
                     std::to_string(min) + ", MAX " + std::to_string(max) + ", COUNT " + std::to_string(count) +
                     "); submit --array=0-N, or give --shard K/N");
  return {id - min, count};
}

}  // namespace

namespace {

// A path as a message shows it: a hostile one may be 100,000 characters long.
std::string shown(const std::string& path) {
  constexpr std::size_t kShown = 120;
  return path.size() <= kShown ? path : path.substr(0, kShown) + "... (" + std::to_string(path.size()) + " characters)";
}

}  // namespace

void check_output_path(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
  if (path.empty()) throw InputError(option + ": give a file path");
  const fs::path p(path);
  std::error_code ec;  // a name too long, a file where a directory should be: the user's to fix
  const fs::file_status st = fs::symlink_status(p, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw InputError(option + ": " + shown(path) + ": " + ec.message() + "; give the path of a file to write");
  if (fs::is_directory(st)) throw InputError(option + ": " + shown(path) + " is a directory; give a file path");
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw InputError(option + ": " + shown(path) +
                     " is not a regular file (a device, a pipe, a socket or a link); give the path of a file to write");
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec))
    throw InputError(option + ": the directory " + shown(dir.string()) + " does not exist; create it first");
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(option + ": cannot write into " + shown(dir.string()) + ": " + std::strerror(errno));
}

void make_output_directory(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
  if (path.empty()) throw InputError(option + ": give a directory path");
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path, ec))
    throw InputError(option + ": cannot make the directory " + shown(path) + ": " +
                     (ec ? ec.message() : std::string("a file of that name is in the way")) +
                     "; give the path of a directory to write into");
}

std::pair<int, int> parse_shard(const std::string& text) {
  if (text == "auto") return shard_from_slurm();
  // Whole tokens only: K and N decimal, 0 <= K < N <= 1e6.
  const auto bad = [&] {
    return InputError("--shard: must be K/N with whole numbers 0 <= K < N <= 1000000, e.g. 0/4 (got \"" + text + "\")");
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size() ||
      text.find('/', slash + 1) != std::string::npos)
    throw bad();
  const auto number = [&](const std::string& t) {
    if (t.empty() || t.size() > 7 || !std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw bad();
    return std::stoi(t);
  };
  const int k = number(text.substr(0, slash)), n = number(text.substr(slash + 1));
  if (n < 1 || n > 1'000'000 || k >= n) throw bad();
  return {k, n};
}

}  // namespace sdem::cli
