#pragma once
/// The result store of a study: one SQLite database (WAL, STRICT tables, user_version = schema
/// version). All SQL of sdem lives here. One realisation = one transaction: a crash or kill
/// leaves either the whole realisation or nothing. docs/DATABASE.md documents the schema.
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/run/realisation.hpp"
#include "ensemble/store/sqlite.hpp"
#include "ensemble/study/reader.hpp"

#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace sdem {

/// 2: records.stage is the stage's index in the study (0 = isotropic), x the cumulative axial
/// strain since the first loading stage. 1 (sdem 0.1 before the stage key): stage names.
inline constexpr int kSchemaVersion = 2;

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

/// What a `runs` row says as a run begins (the store adds the build, the machine and the start).
struct RunStart {
  std::string kind = "run";  ///< "run" or "merge"
  std::string command;       ///< the command line
  int threads = 0;           ///< realisations run at once
  std::string shard;         ///< "K/N"; empty when not sharded
};

class ResultStore {
 public:
  /// Opens `path` (created if missing) under its lock. Refused (InputError, nothing written):
  /// a directory, a file that is not SQLite or is damaged, an SQLite database that is not
  /// sdem's, another schema version or physics identity, another study's database (unless
  /// `start_new`, which deletes an sdem database and its -wal/-shm/-journal first, never anything else).
  ResultStore(const std::string& path, const StudySpec& spec, const std::vector<StudyCase>& cases, bool start_new);

  /// Realisations already in the database (done or failed): (case, replicate).
  std::set<std::pair<int, int>> finished();

  /// Writes one realisation in one transaction: its status, and for a done one its records,
  /// histograms and scalars.
  void write(int case_index, int replicate, std::uint64_t seed, const RealisationResult* result,
             const std::string& error, double seconds);

  /// Inserts this run's `runs` row (ended and exit_status NULL until end_run) and returns its id.
  std::int64_t begin_run(const RunStart& run);
  /// Writes the end time and exit status (kExitOk...) of the row begin_run made.
  void end_run(std::int64_t run_id, int exit_status);

  sql::Database& database() noexcept { return *db_; }
  ~ResultStore();
  ResultStore(const ResultStore&) = delete;
  ResultStore& operator=(const ResultStore&) = delete;

 private:
  DatabaseLock lock_;  // first member: taken before anything is read, released last
  std::unique_ptr<sql::Database> db_;
  int writes_ = 0;
};

/// One row of the `runs` table; the optional fields are empty (or -1) where the row has NULL.
struct RunRecord {
  std::int64_t id = 0;
  std::string kind, sdem_version, host, cpu, command, started;
  int cores = 0, threads = 0;
  std::string ended;     ///< empty: still running, or killed
  std::string shard;     ///< empty: not sharded
  int exit_status = -1;  ///< -1: still running, or killed
  std::string source;    ///< empty: this database's own run
};
/// The `runs` rows in the order they were written (empty for a database written before the table).
std::vector<RunRecord> read_runs(sql::Database& db);
/// "exit 0", "interrupted (exit 3)", "no end recorded (killed, or still running)", ...
std::string describe_exit(const RunRecord& run);

/// Opens an existing sdem database read-only (works on read-only media), checking its schema
/// version; InputError for anything else.
std::unique_ptr<sql::Database> open_results(const std::string& path);

}  // namespace sdem
