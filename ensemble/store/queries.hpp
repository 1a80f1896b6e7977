#pragma once
/// The reads of a results database, each into plain data: what `summary`, `bands`, `compare`,
/// `plan`, the stopping rule and the report compute from (ensemble/stats/ works on these types
/// and holds no SQL). With the writer (store.hpp), the runs table (runs.hpp), the inspection
/// (inspect.hpp) and the merge, the only SQL of sdem.
#include "ensemble/store/sqlite.hpp"
#include "ensemble/study/reader.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace sdem {

/// The study a database holds, as stored (its spec read in today's form, upgrade_stored_study).
struct StoredStudy {
  std::string name;
  std::string spec;     ///< the normalised study (JSON text)
  std::string created;  ///< UTC
  int physics = 0;      ///< the physics identity that wrote it
};
/// InputError naming `path` when the database holds no study.
StoredStudy read_stored_study(sql::Database& db, const std::string& path);

/// What the database says of a case: its sweep parameters and its realisations; and, where the
/// analysis fills it in (stats/completeness.hpp), what the study asks of it in this database.
struct CaseInfo {
  std::string parameters;  ///< JSON object {pointer: value}
  int done = 0;
  int failed = 0;
  int asked = -1;                 ///< realisations asked of this case here (a shard: its share; a stopping
                                  ///< rule: its minimum); -1: not known
  int asked_max = -1;             ///< a stopping rule's max_realisations; else = asked
  bool stopping = false;          ///< the study has a stopping rule
  bool stopped = false;           ///< ... and this case has stopped (complete)
  std::vector<int> absent;        ///< replicates asked for and not in the database (a fixed plan), ascending
  std::vector<int> absent_shard;  ///< the shard each absent replicate belongs to (-1: not sharded)
  /// Realisations asked for and not yet run (0 when not known).
  int not_run() const noexcept {
    if (asked < 0) return 0;
    if (stopping) return stopped ? 0 : std::max(1, asked - done - failed);  // one more at least
    return static_cast<int>(absent.size());
  }
};
std::map<int, CaseInfo> case_info(sql::Database& db);
/// The `cases` table: each case's index and parameters, by index.
std::vector<std::pair<int, nlohmann::json>> case_parameters(sql::Database& db);
/// The stored study's cases with the indices the database gave them (keep_case_indices: a grown
/// sweep's cases are not in the sweep's order); empty when the stored study does not parse.
std::vector<StudyCase> stored_cases(sql::Database& db);
/// One case's done and failed realisations (its parameters left empty).
CaseInfo case_counts(sql::Database& db, int case_index);

/// The values of a quantity on one (case, stage) grid: x ascending, per point (replicate, value).
struct CurveBlock {
  int case_index = 0;
  int stage = 0;
  std::vector<double> x;
  std::vector<std::vector<std::pair<int, double>>> values;
};
/// Curves of a quantity from the records of done realisations, by case, stage and x; one case
/// only when case_index >= 0.
std::vector<CurveBlock> load_curves(sql::Database& db, const std::string& quantity, int case_index = -1);

/// A scalar by case and replicate: case -> replicate -> value (empty when no realisation has it);
/// one case only when case_index >= 0.
std::map<int, std::map<int, double>> load_scalar(sql::Database& db, const std::string& name, int case_index = -1);
/// Every scalar of every case, in replicate order: case -> name -> values.
std::map<int, std::map<std::string, std::vector<double>>> load_scalars(sql::Database& db);

/// A failed realisation and its reason.
struct FailedRealisation {
  int case_index = 0;
  int replicate = 0;
  std::string error;
  std::string finished;  ///< UTC
};
/// By case, then replicate.
std::vector<FailedRealisation> load_failures(sql::Database& db);

/// Mean wall-clock seconds of a case's done realisations (0 when none) [s].
double mean_realisation_seconds(sql::Database& db, int case_index);

/// What one stage of a case cost, over its done realisations (the stage_costs table).
struct StageCost {
  int case_index = 0;
  int stage = 0;     ///< index in the study's stages
  std::string type;  ///< isotropic, oedometer, triaxial, stiffness
  int n = 0;         ///< realisations with a row
  double mean_steps = 0.0;
  double mean_seconds = 0.0;   ///< [s]
  double max_seconds = 0.0;    ///< [s]
  double total_seconds = 0.0;  ///< [s]
};
/// By case, then stage; empty for a database written before sdem kept the table.
std::vector<StageCost> load_stage_costs(sql::Database& db);

/// Every (case, replicate) in the realisations table, done or failed.
std::set<std::pair<int, int>> stored_realisations(sql::Database& db);

/// A row of the realisations table (`sdem export`).
struct RealisationRow {
  int case_index = 0, replicate = 0;
  std::string status;  ///< done or failed
  std::int64_t seed = 0;
  double seconds = 0.0;  ///< wall-clock time [s]
  std::int64_t steps = 0;
};
/// By case, then replicate.
std::vector<RealisationRow> load_realisations(sql::Database& db);
/// Every scalar of every realisation: (case, replicate) -> name -> value.
std::map<std::pair<int, int>, std::map<std::string, double>> load_scalar_rows(sql::Database& db);
/// Every recorded quantity at grid point x (to 1e-9 relative) of stage `stage` (or, stage < 0, of
/// the first stage of each realisation that has it): (case, replicate) -> quantity -> value.
std::map<std::pair<int, int>, std::map<std::string, double>> load_records_at(sql::Database& db, int stage, double x);

/// The recorded quantities the records table holds.
std::set<std::string> stored_quantities(sql::Database& db);

/// Per case the delta/sigma histogram at each realisation's first record (or last), summed over
/// its replicates: (bin centre [-], count), by bin.
std::map<int, std::vector<std::pair<double, double>>> end_histograms(sql::Database& db, bool last);

}  // namespace sdem
