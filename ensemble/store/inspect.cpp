#include "ensemble/store/inspect.hpp"

#include "engine/core/error.hpp"
#include "ensemble/store/schema.hpp"

#include <filesystem>
#include <fstream>
#include <system_error>

namespace sdem {

DatabaseFacts inspect_database(const std::string& path) {
  DatabaseFacts f;
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(status)) return f;
  f.exists = true;
  if (std::filesystem::is_directory(status))
    throw InputError(path + ": is a directory, not a database; give a file path");
  if (!std::filesystem::is_regular_file(status))
    throw InputError(path + ": is not a regular file; give a database file path");
  if (std::filesystem::file_size(path, ec) == 0) {
    f.empty = true;
    return f;
  }
  {
    std::ifstream in(path, std::ios::binary);
    char header[16] = {0};
    in.read(header, sizeof header);
    if (!in || std::memcmp(header, "SQLite format 3", 16) != 0)
      throw InputError(path + ": not an SQLite database (not a file sdem wrote); give another --db");
  }
  try {
    sql::Database db(path, sql::OpenMode::read_only);
    {
      sql::Statement v(db, "PRAGMA user_version");
      v.step();
      f.version = static_cast<int>(v.column_int(0));
    }
    sql::Statement t(db, "SELECT name FROM sqlite_schema WHERE type = 'table'");
    while (t.step()) {
      const std::string name = t.column_text(0);
      ++f.tables;
      if (name == "study") f.has_study = true;
    }
    if (f.has_study && f.version == kSchemaVersion) {
      sql::Statement q(db, "SELECT spec, physics FROM study WHERE id = 1");
      if (q.step()) {
        f.spec = q.column_text(0);
        f.physics = static_cast<int>(q.column_int(1));
      }
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // SQLITE_BUSY after the busy timeout: another program holds a write lock (an sdem writer is
    // refused before this, by its lock file).
    if (std::string(e.what()).find("database is locked") != std::string::npos)
      throw InputError(path + ": locked by another program (SQLite: database is locked); try again when it is done");
    throw InputError(path + ": a damaged SQLite database (" + e.what() + "); give another --db");
  }
  f.sdem = f.has_study && f.version >= 1;
  return f;
}

void refuse_unless_sdem(const std::string& path, const DatabaseFacts& f, const char* doing) {
  if (f.sdem || !f.exists || f.empty) return;
  if (f.tables == 0 && f.version == 0) return;  // an empty SQLite database
  throw InputError(path + ": an SQLite database that is not sdem's (no study table" +
                   (f.version ? ", user_version " + std::to_string(f.version) : std::string()) + "); " + doing +
                   ": give another --db");
}

std::unique_ptr<sql::Database> open_results(const std::string& path) {
  const DatabaseFacts f = inspect_database(path);
  if (!f.exists) throw InputError(path + ": no such database");
  if (f.empty || !f.sdem)
    throw InputError(path + ": not an sdem result database (no study table); give the --db of an sdem run");
  if (f.version == 1)
    throw InputError(path +
                     ": schema version 1 (an older sdem: records keyed by stage name, strain per stage); this "
                     "sdem reads version " +
                     std::to_string(kSchemaVersion) +
                     " and would misread it: run the study again into a new database (sdem run STUDY --new)");
  if (f.version != kSchemaVersion)
    throw InputError(path + ": not an sdem database of schema version " + std::to_string(kSchemaVersion) +
                     " (user_version " + std::to_string(f.version) + ")");
  return std::make_unique<sql::Database>(path, sql::OpenMode::read_only);
}

}  // namespace sdem
