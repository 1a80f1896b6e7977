#include "ensemble/store/store.hpp"

#include "ensemble/run/provenance.hpp"

#include "engine/core/error.hpp"
#include "engine/core/physics_version.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <limits>

namespace sdem {
namespace {

const char* kSchema = R"SQL(
CREATE TABLE IF NOT EXISTS study (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  name TEXT NOT NULL,
  spec TEXT NOT NULL,          -- the normalised study (JSON)
  hash TEXT NOT NULL,          -- hash of spec
  sdem_version TEXT NOT NULL,
  physics INTEGER NOT NULL,    -- kPhysicsVersion of the build that wrote it
  created TEXT NOT NULL
) STRICT;
CREATE TABLE IF NOT EXISTS cases (
  case_index INTEGER PRIMARY KEY,
  parameters TEXT NOT NULL     -- JSON object {pointer: value}
) STRICT;
CREATE TABLE IF NOT EXISTS realisations (
  case_index INTEGER NOT NULL REFERENCES cases(case_index),
  replicate INTEGER NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('done', 'failed')),
  error TEXT,
  seed INTEGER NOT NULL,
  seconds REAL NOT NULL,
  steps INTEGER NOT NULL,
  finished TEXT NOT NULL,
  PRIMARY KEY (case_index, replicate)
) STRICT;
CREATE TABLE IF NOT EXISTS records (
  case_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  record_index INTEGER NOT NULL,
  stage INTEGER NOT NULL,      -- index of the stage in the study's stages (0 = isotropic)
  x REAL NOT NULL,             -- grid point: axial strain since the first loading stage, cumulative
  quantity TEXT NOT NULL,
  value REAL NOT NULL,
  PRIMARY KEY (case_index, replicate, record_index, quantity)
) STRICT;
CREATE TABLE IF NOT EXISTS histograms (
  case_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  record_index INTEGER NOT NULL,
  bin INTEGER NOT NULL,
  lower REAL NOT NULL,         -- delta / sigma
  upper REAL NOT NULL,
  count INTEGER NOT NULL,
  mean_force REAL NOT NULL,    -- N
  PRIMARY KEY (case_index, replicate, record_index, bin)
) STRICT;
-- One row per `sdem run` (and `sdem merge`) that wrote to this database; merge copies the
-- shards' rows (source = the shard database). Added in schema 2 without a version change: a
-- database written before has no rows for its earlier runs.
CREATE TABLE IF NOT EXISTS runs (
  run_id INTEGER PRIMARY KEY,
  uid TEXT NOT NULL UNIQUE,    -- host, pid and start time: a merge never copies a row twice
  kind TEXT NOT NULL CHECK (kind IN ('run', 'merge')),
  sdem_version TEXT NOT NULL,  -- what `sdem --version` prints: version, commit, compiler, flags
  host TEXT NOT NULL,
  cpu TEXT NOT NULL,           -- model name
  cores INTEGER NOT NULL,      -- hardware threads the process could use
  command TEXT NOT NULL,       -- the command line, quoted as a shell re-runs it
  started TEXT NOT NULL,       -- UTC, ISO 8601
  ended TEXT,                  -- NULL: still running, or killed before it could write
  threads INTEGER NOT NULL,    -- realisations run at once (0 for a merge)
  shard TEXT,                  -- 'K/N', NULL when not sharded
  exit_status INTEGER,         -- 0 ok, 1 failures, 2 bad input, 3 interrupted; NULL as ended
  source TEXT                  -- rows copied by merge: the database they were copied from
) STRICT;
CREATE TABLE IF NOT EXISTS scalars (
  case_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  name TEXT NOT NULL,
  value REAL NOT NULL,
  PRIMARY KEY (case_index, replicate, name)
) STRICT;
-- Two-pass standard deviations (mean first, then the squared deviations): the one-pass form
-- sum x^2 - n mean^2 cancels to noise when every replicate agrees. Views are recreated on open.
DROP VIEW IF EXISTS curve_stats;
CREATE VIEW curve_stats AS
  SELECT r.case_index, r.stage, r.x, r.quantity, COUNT(*) AS n, m.mean AS mean,
         CASE WHEN COUNT(*) > 1
              THEN sqrt(SUM((r.value - m.mean) * (r.value - m.mean)) / (COUNT(*) - 1))
         END AS sd
  FROM records r
  JOIN (SELECT case_index, stage, x, quantity, AVG(value) AS mean FROM records
        GROUP BY case_index, stage, x, quantity) m USING (case_index, stage, x, quantity)
  GROUP BY r.case_index, r.stage, r.x, r.quantity;
DROP VIEW IF EXISTS scalar_stats;
CREATE VIEW scalar_stats AS
  SELECT s.case_index, s.name, COUNT(*) AS n, m.mean AS mean,
         CASE WHEN COUNT(*) > 1
              THEN sqrt(SUM((s.value - m.mean) * (s.value - m.mean)) / (COUNT(*) - 1))
         END AS sd
  FROM scalars s
  JOIN (SELECT case_index, name, AVG(value) AS mean FROM scalars GROUP BY case_index, name) m
    USING (case_index, name)
  GROUP BY s.case_index, s.name;
)SQL";

std::string hash_text(const std::string& s) {
  // FNV-1a 64: identifies the spec; equality of the spec text itself is what is checked.
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// Fault injection for the crash tests: SDEM_TEST_CRASH_IN_WRITE=N ends the process in the middle
// of the N-th realisation's transaction, as a kill -9 would.
int crash_in_write() {
  const char* v = std::getenv("SDEM_TEST_CRASH_IN_WRITE");
  return v ? std::atoi(v) : 0;
}

}  // namespace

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

// Refuses at once, before SQLite is asked anything, a database whose lock another sdem holds: its
// writer may be inside a transaction, and a read would wait for SQLite's busy timeout and then
// fail with "database is locked". Creates nothing (a missing lock file: nobody holds it).
void refuse_if_in_use(const std::string& db_path) {
  const int fd = ::open((db_path + ".lock").c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) refuse_in_use(db_path, fd);
  ::close(fd);  // free now; DatabaseLock takes it for real next
}

}  // namespace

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

namespace {

void refuse_unless_sdem(const std::string& path, const DatabaseFacts& f, const char* doing) {
  if (f.sdem || !f.exists || f.empty) return;
  if (f.tables == 0 && f.version == 0) return;  // an empty SQLite database
  throw InputError(path + ": an SQLite database that is not sdem's (no study table" +
                   (f.version ? ", user_version " + std::to_string(f.version) : std::string()) + "); " + doing +
                   ": give another --db");
}

}  // namespace

ResultStore::ResultStore(const std::string& path, const StudySpec& spec, const std::vector<StudyCase>& cases,
                         bool start_new)
    : lock_((refuse_if_in_use(path),
             refuse_unless_sdem(path, inspect_database(path), start_new ? "not deleted" : "not changed"), path)) {
  // Everything is checked read-only before anything is written or deleted: once before the lock
  // file is made (a foreign file gets no lock file beside it), then again under the lock.
  const DatabaseFacts facts = inspect_database(path);
  refuse_unless_sdem(path, facts, start_new ? "not deleted" : "not changed");
  const std::string text = to_json(spec).dump();
  if (start_new) {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(path + std::string(suffix));
  } else if (facts.sdem) {
    if (facts.version != kSchemaVersion)
      throw InputError(path + ": schema version " + std::to_string(facts.version) +
                       " (an older sdem), this sdem writes " + std::to_string(kSchemaVersion) +
                       "; give another --db, or --new to replace it");
    if (!facts.spec.empty() && facts.physics != kPhysicsVersion)
      throw InputError(path + ": written with physics identity " + std::to_string(facts.physics) + ", this build has " +
                       std::to_string(kPhysicsVersion) +
                       " (the laws or the integrator changed on purpose): its results "
                       "would mix; give another --db, or --new to start again");
    if (!facts.spec.empty() && upgrade_stored_study(facts.spec) != text)
      throw InputError(path +
                       ": this database holds the results of a different study (the stored normalised "
                       "study differs from " +
                       spec.name + "); give another --db, or --new to replace it");
  }
  db_ = std::make_unique<sql::Database>(path);
  db_->exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;");
  db_->exec(kSchema);
  db_->exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  sql::Statement q(*db_, "SELECT spec FROM study WHERE id = 1");
  if (q.step()) return;
  sql::Transaction t(*db_);
  sql::Statement ins(*db_, "INSERT INTO study VALUES (1, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, spec.name)
      .bind(2, text)
      .bind(3, hash_text(text))
      .bind(4, std::string(SDEM_VERSION))
      .bind(5, kPhysicsVersion)
      .bind(6, now_utc())
      .run();
  sql::Statement c(*db_, "INSERT INTO cases VALUES (?, ?)");
  for (const StudyCase& sc : cases) c.bind(1, sc.index).bind(2, sc.parameters.dump()).run();
  t.commit();
}

ResultStore::~ResultStore() {
  // Fold the WAL back and leave WAL mode: a finished database is one self-contained file, which
  // readers open without creating -wal/-shm files (so also from read-only media). The next
  // run switches WAL on again. Fails harmlessly while a reader is connected.
  if (db_) sqlite3_exec(db_->handle(), "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr);
}

std::set<std::pair<int, int>> ResultStore::finished() {
  std::set<std::pair<int, int>> out;
  sql::Statement q(*db_, "SELECT case_index, replicate FROM realisations");
  while (q.step()) out.insert({static_cast<int>(q.column_int(0)), static_cast<int>(q.column_int(1))});
  return out;
}

void ResultStore::write(int case_index, int replicate, std::uint64_t seed, const RealisationResult* result,
                        const std::string& error, double seconds) {
  ++writes_;
  const int crash = crash_in_write();
  sql::Transaction t(*db_);
  if (result) {
    sql::Statement rec(*db_, "INSERT INTO records VALUES (?, ?, ?, ?, ?, ?, ?)");
    sql::Statement hist(*db_, "INSERT INTO histograms VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    for (std::size_t i = 0; i < result->records.size(); ++i) {
      const LabRecord& r = result->records[i];
      for (const RecordQuantity& q : record_quantities()) {
        const double value = q.read(r);
        if (!std::isnan(value))  // quantities of another kind of stage (the moduli) are not stored
          rec.bind(1, case_index)
              .bind(2, replicate)
              .bind(3, static_cast<int>(i))
              .bind(4, r.stage_index)
              .bind(5, r.nominal_strain)
              .bind(6, q.name)
              .bind(7, value)
              .run();
      }
      for (std::size_t b = 0; b < r.cases.bin_count.size(); ++b)
        hist.bind(1, case_index)
            .bind(2, replicate)
            .bind(3, static_cast<int>(i))
            .bind(4, static_cast<int>(b))
            .bind(5, r.cases.bin_min + b * r.cases.bin_width)
            .bind(6, r.cases.bin_min + (b + 1) * r.cases.bin_width)
            .bind(7, static_cast<std::int64_t>(r.cases.bin_count[b]))
            .bind(8, r.cases.bin_mean_force[b])
            .run();
      if (crash == writes_ && i == result->records.size() / 2) std::_Exit(9);  // test: killed mid-transaction
    }
    sql::Statement sc(*db_, "INSERT INTO scalars VALUES (?, ?, ?, ?)");
    for (const auto& [name, value] : realisation_scalars(*result))
      sc.bind(1, case_index).bind(2, replicate).bind(3, name).bind(4, value).run();
  }
  std::uint64_t steps = 0;
  if (result)
    for (const StageSummary& s : result->stages) steps += s.steps;
  sql::Statement st(*db_, "INSERT INTO realisations VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  st.bind(1, case_index).bind(2, replicate).bind(3, std::string(result ? "done" : "failed"));
  if (result)
    st.bind_null(4);
  else
    st.bind(4, error);
  st.bind(5, static_cast<std::int64_t>(seed))
      .bind(6, seconds)
      .bind(7, static_cast<std::int64_t>(steps))
      .bind(8, now_utc())
      .run();
  t.commit();
}

std::int64_t ResultStore::begin_run(const RunStart& run) {
  const MachineInfo m = this_machine();
  const std::string started = now_utc();
  const auto ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  const std::string uid = m.host + ":" + std::to_string(::getpid()) + ":" + std::to_string(ns);
  sql::Statement ins(*db_,
                     "INSERT INTO runs (uid, kind, sdem_version, host, cpu, cores, command, started, threads, shard) "
                     "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  ins.bind(1, uid)
      .bind(2, run.kind)
      .bind(3, version_line())
      .bind(4, m.host)
      .bind(5, m.cpu)
      .bind(6, m.cores)
      .bind(7, run.command)
      .bind(8, started)
      .bind(9, run.threads);
  if (run.shard.empty())
    ins.bind_null(10);
  else
    ins.bind(10, run.shard);
  ins.run();
  return sqlite3_last_insert_rowid(db_->handle());
}

void ResultStore::end_run(std::int64_t run_id, int exit_status) {
  sql::Statement up(*db_, "UPDATE runs SET ended = ?, exit_status = ? WHERE run_id = ?");
  up.bind(1, now_utc()).bind(2, exit_status).bind(3, run_id).run();
}

std::vector<RunRecord> read_runs(sql::Database& db) {
  std::vector<RunRecord> out;
  {
    sql::Statement has(db, "SELECT 1 FROM sqlite_schema WHERE type = 'table' AND name = 'runs'");
    if (!has.step()) return out;
  }
  sql::Statement q(db,
                   "SELECT run_id, kind, sdem_version, host, cpu, cores, command, started, ended, threads, shard, "
                   "exit_status, source FROM runs ORDER BY run_id");
  while (q.step()) {
    RunRecord r;
    r.id = q.column_int(0);
    r.kind = q.column_text(1);
    r.sdem_version = q.column_text(2);
    r.host = q.column_text(3);
    r.cpu = q.column_text(4);
    r.cores = static_cast<int>(q.column_int(5));
    r.command = q.column_text(6);
    r.started = q.column_text(7);
    if (!q.column_is_null(8)) r.ended = q.column_text(8);
    r.threads = static_cast<int>(q.column_int(9));
    if (!q.column_is_null(10)) r.shard = q.column_text(10);
    if (!q.column_is_null(11)) r.exit_status = static_cast<int>(q.column_int(11));
    if (!q.column_is_null(12)) r.source = q.column_text(12);
    out.push_back(std::move(r));
  }
  return out;
}

std::string describe_exit(const RunRecord& run) {
  switch (run.exit_status) {
    case -1:
      return "no end recorded (killed, or still running)";
    case kExitOk:
      return "exit 0";
    case kExitFailure:
      return "failures (exit 1)";
    case kExitBadInput:
      return "bad input (exit 2)";
    case kExitInterrupted:
      return "interrupted, resumable (exit 3)";
    default:
      return "exit " + std::to_string(run.exit_status);
  }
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
