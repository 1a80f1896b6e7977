#pragma once
/// The writer of a study's results: one SQLite database (WAL, STRICT tables, user_version = schema
/// version). One realisation = one transaction: a crash or kill leaves either the whole
/// realisation or nothing. docs/DATABASE.md documents the schema. The SQL of sdem is all in
/// ensemble/store/: this writer, the schema (schema.cpp), the reads (queries.hpp), the lock, the
/// inspection of a file, the runs table and the merge.
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/realisation/realisation.hpp"
#include "ensemble/store/inspect.hpp"
#include "ensemble/store/lock.hpp"
#include "ensemble/store/runs.hpp"
#include "ensemble/store/schema.hpp"
#include "ensemble/store/sqlite.hpp"
#include "ensemble/study/reader.hpp"

#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace sdem {

class ResultStore {
 public:
  /// Opens `path` (created if missing) under its lock. Refused (InputError, nothing written):
  /// a directory, a file that is not SQLite or is damaged, an SQLite database that is not
  /// sdem's, another schema version or physics identity, another study's database (unless
  /// `start_new`, which deletes an sdem database and its -wal/-shm/-journal first, never anything else).
  /// A study that only grew (study/growth.hpp: a count raised, values added to the sweep, the
  /// notes edited) is the same study: begin_run stores the new text, inserts the new cases and
  /// records the change in `study_changes`. `cases` take the indices the database gave them
  /// (keep_case_indices; new cases the next free ones), sorted by index.
  ResultStore(const std::string& path, const StudySpec& spec, std::vector<StudyCase>& cases, bool start_new);

  /// Realisations already in the database (done or failed): (case, replicate).
  std::set<std::pair<int, int>> finished();

  /// Writes one realisation in one transaction: its status, and for a done one its records,
  /// histograms, scalars and the steps and seconds of each stage (stage_costs).
  void write(int case_index, int replicate, std::uint64_t seed, const RealisationResult* result,
             const std::string& error, double seconds);

  /// Inserts this run's `runs` row (ended and exit_status NULL until end_run) and returns its id;
  /// for a grown study, in the same transaction, the new study text and its `study_changes` row.
  std::int64_t begin_run(const RunStart& run);
  /// What this run changes in the stored study ("" when nothing): "realisations 2 -> 4".
  const std::string& growth() const noexcept { return growth_; }
  /// Writes the end time and exit status (kExitOk...) of the row begin_run made.
  void end_run(std::int64_t run_id, int exit_status);

  sql::Database& database() noexcept { return *db_; }
  ~ResultStore();
  ResultStore(const ResultStore&) = delete;
  ResultStore& operator=(const ResultStore&) = delete;

 private:
  DatabaseLock lock_;  // first member: taken before anything is read, released last
  std::unique_ptr<sql::Database> db_;
  std::vector<std::string> stage_types_;  // of the study's stages, in order
  int writes_ = 0;
  std::string text_;      // the study's normalised text, as this run stores it
  std::string growth_;    // the change begin_run records; empty when the study is the stored one
  std::string previous_;  // the stored text the change replaces
  std::vector<std::pair<int, std::string>> new_cases_;  // index and parameters of the cases it adds
};

}  // namespace sdem
