#include "ensemble/io/text.hpp"

#include "engine/core/error.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

namespace sdem {

std::string format_text(const char* format, ...) {
  va_list args;
  va_start(args, format);
  va_list copy;
  va_copy(copy, args);
  const int size = std::vsnprintf(nullptr, 0, format, copy);
  va_end(copy);
  std::string out(size > 0 ? static_cast<std::size_t>(size) : 0, '\0');
  if (size > 0) std::vsnprintf(out.data(), out.size() + 1, format, args);
  va_end(args);
  return out;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

std::string csv_number(double value) { return std::isnan(value) ? std::string() : format_text("%.10g", value); }

nlohmann::json json_number(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(); }

void write_file_whole(const std::string& path, const std::string& bytes) {
  // The rename below replaces what `path` names: never a device, a pipe or a socket (as root, a
  // rename onto /dev/zero would replace the device node with the file).
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw InputError(path +
                     ": not a regular file (a directory, a device, a pipe, a socket or a link); give "
                     "the path of a file to write");
  const std::string part = path + ".part";
  {
    std::ofstream f(part, std::ios::binary | std::ios::trunc);
    f << bytes;
    f.flush();
    if (!f) {
      const std::string why = std::strerror(errno);
      f.close();
      std::remove(part.c_str());
      throw RunFailure(part + ": writing failed: " + why);
    }
  }
  if (std::rename(part.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(part.c_str());
    throw RunFailure(path + ": cannot move the finished file into place: " + why);
  }
}

}  // namespace sdem

namespace sdem {
namespace {

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a named pipe";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

std::string read_file_bounded(const std::string& path, std::size_t limit, const std::string& what) {
  const std::string rule = what + " is a regular file of at most " + std::to_string(limit) + " bytes";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(path + ": cannot read it (" + std::strerror(errno) + "); " + rule);
  if (!S_ISREG(st.st_mode)) throw InputError(path + ": " + kind_of(st.st_mode) + "; " + rule);
  // O_NONBLOCK: a FIFO put in its place since the stat does not block the open.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw InputError(path + ": cannot open it (" + std::strerror(errno) + "); " + rule);
  std::string bytes;
  char buffer[65536];
  while (bytes.size() <= limit) {
    const std::size_t want = std::min(sizeof buffer, limit + 1 - bytes.size());
    const ssize_t got = ::read(fd, buffer, want);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw InputError(path + ": reading it failed (" + why + ")");
    }
    if (got == 0) break;
    bytes.append(buffer, static_cast<std::size_t>(got));
  }
  ::close(fd);
  if (bytes.size() > limit) throw InputError(path + ": more than " + std::to_string(limit) + " bytes; " + rule);
  return bytes;
}

}  // namespace sdem
