#pragma once
/// The result store of a study: one SQLite database (WAL, STRICT tables, user_version = schema
/// version). All SQL of sdem lives here. One realisation = one transaction: a crash or kill
/// leaves either the whole realisation or nothing. docs/DATABASE.md documents the schema.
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

/// Quantities stored per record (long format), in this order. Stable names (docs/DATABASE.md).
const std::vector<std::string>& record_quantities();
/// Names of the per-realisation scalars, in the order realisation_scalars() gives them.
const std::vector<std::string>& scalar_names();
/// Values of one record, in the order of record_quantities().
std::vector<double> record_values(const LabRecord& r);
/// Per-realisation scalars (name, value) from its records.
std::vector<std::pair<std::string, double>> realisation_scalars(const std::vector<LabRecord>& records);

class ResultStore {
 public:
  /// Opens `path` (created if missing). A database made from another study is refused unless
  /// `start_new`, which deletes it first.
  ResultStore(const std::string& path, const StudySpec& spec, const std::vector<StudyCase>& cases, bool start_new);

  /// Realisations already in the database (done or failed): (case, replicate).
  std::set<std::pair<int, int>> finished();

  /// Writes one realisation in one transaction: its status, and for a done one its records,
  /// histograms and scalars.
  void write(int case_index, int replicate, std::uint64_t seed, const RealisationResult* result,
             const std::string& error, double seconds);

  sql::Database& database() noexcept { return *db_; }

 private:
  std::unique_ptr<sql::Database> db_;
  int writes_ = 0;
};

/// Opens an existing database read-only, checking its schema version.
std::unique_ptr<sql::Database> open_results(const std::string& path);

}  // namespace sdem
