// Option checks several commands share: output paths and --shard.
#include "ensemble/commands/command.hpp"

#include "ensemble/io/array_task.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>

namespace sdem::cli {
namespace {

// --shard auto[/N]: the array task's K and N from its scheduler (ensemble/io/array_task.hpp).
std::pair<int, int> shard_from_scheduler(const std::string& text, const std::string& scheduler) {
  std::optional<int> count;
  if (text != "auto") {
    const std::string n = text.substr(5);
    if (n.empty() || n.size() > 7 || !std::all_of(n.begin(), n.end(), [](char c) { return c >= '0' && c <= '9'; }) ||
        std::stoi(n) < 1 || std::stoi(n) > 1'000'000)
      throw InputError("--shard: auto/N needs the array's task count N, a whole number 1 to 1000000 (got \"" + text +
                       "\")");
    count = std::stoi(n);
  }
  const ArrayTask t = array_task([](const char* name) { return std::getenv(name); }, count, scheduler);
  return {t.k, t.n};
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

std::pair<int, int> parse_shard(const std::string& text, const std::string& scheduler) {
  if (text == "auto" || text.rfind("auto/", 0) == 0) return shard_from_scheduler(text, scheduler);
  if (!scheduler.empty()) throw InputError("--scheduler: only with --shard auto (got --shard " + text + ")");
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
