#pragma once
/// The lock of a database that is being written: one sdem run or merge at a time.
#include <string>

namespace sdem {

/// An exclusive lock on `DB.lock` beside a database (flock), held for the lifetime of the
/// object and released by the kernel on any exit, SIGKILL included; the file holds the pid of
/// the holder. A second holder gets InputError "database in use by pid N" at once.
class DatabaseLock {
 public:
  explicit DatabaseLock(const std::string& db_path);
  ~DatabaseLock();
  DatabaseLock(const DatabaseLock&) = delete;
  DatabaseLock& operator=(const DatabaseLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

/// InputError at once when another process holds the lock of `db_path` (before SQLite is asked
/// anything: a writer inside a transaction would make a read wait, then fail). Creates nothing.
void refuse_if_in_use(const std::string& db_path);

}  // namespace sdem
