#include "ensemble/store/sqlite.hpp"

#include "engine/core/error.hpp"

#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <filesystem>

namespace sdem::sql {

namespace {

// RFC 3986 escaping of a path for an SQLite file: URI.
std::string uri_path(const std::string& path) {
  std::string out;
  for (unsigned char c : path) {
    if (std::isalnum(c) || c == '/' || c == '.' || c == '-' || c == '_' || c == '~') {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

// A writer killed inside a rollback-journal transaction leaves a hot journal beside the file: the
// file may hold half of that transaction, and only a connection that can write may roll it back
// (a read-only one fails with SQLITE_READONLY_ROLLBACK). sdem's stores run in WAL mode, but when a
// store closes, the switch back to a rollback journal writes the header through one, so a kill at
// that moment leaves one. SQLite rolls a hot journal back on the first read of a read-write
// connection, under its locks, and only when no live writer holds it; the file then holds its last
// committed state, with every finished result. A read-only open lets it do that first.
void roll_back_hot_journal(const std::string& path, bool dir_writable) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path + "-journal", ec);
  if (ec || size == 0 || !std::filesystem::exists(path)) return;
  if (!dir_writable || ::access(path.c_str(), W_OK) != 0)
    throw InputError(path + ": a writer was killed inside a transaction (" + path +
                     "-journal remains) and the file cannot be written here, so that transaction cannot be "
                     "rolled back; open it once where it can be written (sdem run on the same study resumes it)");
  sqlite3* db = nullptr;
  int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr);
  if (rc == SQLITE_OK) {
    sqlite3_busy_timeout(db, 10000);
    rc = sqlite3_exec(db, "SELECT count(*) FROM sqlite_schema", nullptr, nullptr, nullptr);
  }
  const std::string msg = db ? sqlite3_errmsg(db) : "out of memory";
  sqlite3_close(db);
  if (rc != SQLITE_OK && rc != SQLITE_NOTADB)  // a file that is not a database is named as such by the caller
    throw RunFailure(path + ": rolling back the transaction a killed writer left (" + path + "-journal): " + msg);
}

}  // namespace

Database::Database(const std::string& path, OpenMode mode) : path_(path) {
  int flags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  std::string name = path;
  if (mode == OpenMode::read_only) {
    flags = SQLITE_OPEN_READONLY | SQLITE_OPEN_URI;
    const std::filesystem::path dir = std::filesystem::absolute(path).parent_path();
    const bool dir_writable = ::access(dir.c_str(), W_OK) == 0;
    roll_back_hot_journal(path, dir_writable);
    const bool wal = std::filesystem::exists(path + "-wal");
    name = "file:" + uri_path(std::filesystem::absolute(path).string()) + "?mode=ro" +
           (!dir_writable && !wal ? "&immutable=1" : "");
  }
  if (sqlite3_open_v2(name.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path + ": cannot open the database: " + msg);
  }
  sqlite3_busy_timeout(db_, 10000);
  // Defensive: what a damaged or hostile file holds in its schema (views, triggers, defaults)
  // cannot call functions with side effects, SQL cannot corrupt the file on purpose (writable
  // schema, raw page writes), and each b-tree cell is checked as its page is read.
  sqlite3_db_config(db_, SQLITE_DBCONFIG_DEFENSIVE, 1, nullptr);
  sqlite3_db_config(db_, SQLITE_DBCONFIG_TRUSTED_SCHEMA, 0, nullptr);
  sqlite3_exec(db_, "PRAGMA cell_size_check = ON", nullptr, nullptr, nullptr);
}

Database::~Database() { sqlite3_close(db_); }

void Database::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw RunFailure(path_ + ": " + msg);
  }
}

Statement::Statement(Database& db, const std::string& sql) : db_(db) {
  if (sqlite3_prepare_v2(db.handle(), sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK)
    throw RunFailure(db.path() + ": " + sqlite3_errmsg(db.handle()) + " in: " + sql);
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::bind(int i, double v) {
  sqlite3_bind_double(stmt_, i, v);
  return *this;
}
Statement& Statement::bind(int i, std::int64_t v) {
  sqlite3_bind_int64(stmt_, i, v);
  return *this;
}
Statement& Statement::bind(int i, const std::string& v) {
  sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  return *this;
}
Statement& Statement::bind_null(int i) {
  sqlite3_bind_null(stmt_, i);
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  throw RunFailure(db_.path() + ": " + sqlite3_errmsg(db_.handle()));
}

void Statement::run() {
  step();
  reset();
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

double Statement::column_double(int i) const { return sqlite3_column_double(stmt_, i); }
std::int64_t Statement::column_int(int i) const { return sqlite3_column_int64(stmt_, i); }
std::string Statement::column_text(int i) const {
  const auto* t = sqlite3_column_text(stmt_, i);
  return t ? reinterpret_cast<const char*>(t) : "";
}
bool Statement::column_is_null(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }

Transaction::Transaction(Database& db) : db_(db) { db_.exec("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  if (!done_) sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  db_.exec("COMMIT");
  done_ = true;
}

bool has_table(Database& db, const std::string& table, const std::string& schema) {
  Statement q(db, "SELECT 1 FROM " + schema + ".sqlite_schema WHERE type = 'table' AND name = ?");
  q.bind(1, table);
  return q.step();
}

}  // namespace sdem::sql
