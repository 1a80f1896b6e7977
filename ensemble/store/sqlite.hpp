#pragma once
/// Thin RAII over the SQLite C API: Database (one connection), Statement (prepared once, reset
/// after each use), Transaction (BEGIN IMMEDIATE; rolls back in its destructor unless committed,
/// and that destructor never throws). Errors throw RunFailure with SQLite's message.
#include <sqlite3.h>

#include <cstdint>
#include <string>

namespace sdem::sql {

/// How a database is opened: read-write (created if missing), or read-only through a URI
/// (`mode=ro`; also `immutable=1` when the file's directory is not writable and there is no
/// -wal file: then SQLite cannot make its -shm file, and with no WAL nothing committed is missed).
/// A read-only open first lets SQLite roll back the hot journal a killed writer left, if there is
/// one (only a connection that may write can), and names the case when the file is read-only.
enum class OpenMode { read_write, read_only };

class Database {
 public:
  explicit Database(const std::string& path, OpenMode mode = OpenMode::read_write);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(const std::string& sql);
  sqlite3* handle() const noexcept { return db_; }
  const std::string& path() const noexcept { return path_; }

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

class Statement {
 public:
  Statement(Database& db, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, double v);
  Statement& bind(int index, std::int64_t v);
  Statement& bind(int index, int v) { return bind(index, static_cast<std::int64_t>(v)); }
  Statement& bind(int index, const std::string& v);
  Statement& bind_null(int index);
  /// Steps once; true while a row is available.
  bool step();
  /// Runs a statement that returns no rows, then resets it.
  void run();
  void reset();

  double column_double(int i) const;
  std::int64_t column_int(int i) const;
  std::string column_text(int i) const;
  bool column_is_null(int i) const;

 private:
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

/// Whether `schema` ("main", or an attached database's name) has a table called `table`.
bool has_table(Database& db, const std::string& table, const std::string& schema = "main");

}  // namespace sdem::sql
