#include "ensemble/store/lock.hpp"

#include "engine/core/error.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace sdem {
namespace {

// The refusal of a database whose lock file `fd` another process holds (closes fd).
[[noreturn]] void refuse_in_use(const std::string& db_path, int fd) {
  char buf[32] = {0};
  const ssize_t got = ::pread(fd, buf, sizeof buf - 1, 0);
  ::close(fd);
  const std::string pid = got > 0 ? std::string(buf, static_cast<std::size_t>(got)) : std::string("?");
  throw InputError(db_path + ": database in use by pid " + pid.substr(0, pid.find('\n')) +
                   " (another sdem run or merge); wait for it to finish, or give another --db");
}

}  // namespace

// A missing lock file: nobody holds it.
void refuse_if_in_use(const std::string& db_path) {
  const int fd = ::open((db_path + ".lock").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) refuse_in_use(db_path, fd);
  ::close(fd);  // free now; DatabaseLock takes it for real next
}

DatabaseLock::DatabaseLock(const std::string& db_path) : path_(db_path + ".lock") {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(path_ + ": cannot create the lock file: " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int fd = fd_;
    fd_ = -1;
    refuse_in_use(db_path, fd);
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock holds without the pid; only the message of a second process loses it.
  }
}

DatabaseLock::~DatabaseLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock (the kernel does so on any exit, SIGKILL included)
}

}  // namespace sdem
