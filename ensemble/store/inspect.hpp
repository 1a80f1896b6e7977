#pragma once
/// What a path holds, read before anything is written: refusals of what is not an sdem database
/// of this schema, and the opening of one for reading.
#include "ensemble/store/sqlite.hpp"

#include <memory>
#include <string>

namespace sdem {

/// What a path holds, read without writing anything: InputError for a directory, a file that
/// is not SQLite, or a damaged one.
struct DatabaseFacts {
  bool exists = false;
  bool empty = false;  ///< a 0-byte file
  bool sdem = false;   ///< has sdem's study table and a schema version
  bool has_study = false;
  int version = 0;  ///< PRAGMA user_version
  int tables = 0;
  int physics = 0;   ///< the physics identity that wrote it (current schema only)
  std::string spec;  ///< the stored normalised study (current schema only)
};
DatabaseFacts inspect_database(const std::string& path);

/// InputError unless `f` (of `path`) is an sdem database, a missing or 0-byte file, or an empty
/// SQLite database; `doing` says what was not done ("not changed").
void refuse_unless_sdem(const std::string& path, const DatabaseFacts& f, const char* doing);

/// Opens an existing sdem database read-only (works on read-only media), checking its schema
/// version; InputError for anything else.
std::unique_ptr<sql::Database> open_results(const std::string& path);

}  // namespace sdem
