#include "ensemble/store/store.hpp"

#include "engine/core/error.hpp"

#include <algorithm>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>

namespace sdem {
namespace {

const char* kSchema = R"SQL(
CREATE TABLE IF NOT EXISTS study (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  name TEXT NOT NULL,
  spec TEXT NOT NULL,          -- the normalised study (JSON)
  hash TEXT NOT NULL,          -- hash of spec
  sdem_version TEXT NOT NULL,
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
CREATE TABLE IF NOT EXISTS scalars (
  case_index INTEGER NOT NULL,
  replicate INTEGER NOT NULL,
  name TEXT NOT NULL,
  value REAL NOT NULL,
  PRIMARY KEY (case_index, replicate, name)
) STRICT;
CREATE VIEW IF NOT EXISTS curve_stats AS
  SELECT case_index, stage, x, quantity, COUNT(*) AS n, AVG(value) AS mean,
         CASE WHEN COUNT(*) > 1
              THEN sqrt(max(SUM(value * value) - COUNT(*) * AVG(value) * AVG(value), 0) / (COUNT(*) - 1))
         END AS sd
  FROM records GROUP BY case_index, stage, x, quantity;
CREATE VIEW IF NOT EXISTS scalar_stats AS
  SELECT case_index, name, COUNT(*) AS n, AVG(value) AS mean,
         CASE WHEN COUNT(*) > 1
              THEN sqrt(max(SUM(value * value) - COUNT(*) * AVG(value) * AVG(value), 0) / (COUNT(*) - 1))
         END AS sd
  FROM scalars GROUP BY case_index, name;
)SQL";

std::string now_utc() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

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

const std::vector<std::string>& record_quantities() {
  static const std::vector<std::string> names = {
      "axial_strain", "volumetric_strain", "porosity", "mean_stress", "deviatoric_stress", "axial_stress",
      "lateral_stress", "stress_xx", "stress_yy", "stress_zz", "stress_xy", "stress_xz", "stress_yz",
      "wall_stress_xx", "wall_stress_yy", "wall_stress_zz", "coordination", "mechanical_coordination",
      "case_I_share", "case_II_share", "case_III_share", "case_I_force", "case_II_force", "case_III_force",
      "unbalanced", "kinetic_energy", "inertial_number"};
  return names;
}

std::vector<double> record_values(const LabRecord& r) {
  const Mat3& s = r.stress_contacts;
  const double lateral = 0.5 * (s(0, 0) + s(1, 1));
  return {r.axial_strain, r.volumetric_strain, r.porosity, s.trace() / 3.0, s(2, 2) - lateral, s(2, 2), lateral,
          s(0, 0), s(1, 1), s(2, 2), 0.5 * (s(0, 1) + s(1, 0)), 0.5 * (s(0, 2) + s(2, 0)), 0.5 * (s(1, 2) + s(2, 1)),
          r.stress_walls(0, 0), r.stress_walls(1, 1), r.stress_walls(2, 2), r.coordination.mean,
          r.coordination.mechanical, r.cases.share[0], r.cases.share[1], r.cases.share[2],
          r.cases.mean_normal_force[0], r.cases.mean_normal_force[1], r.cases.mean_normal_force[2], r.unbalanced,
          r.kinetic_energy, r.inertial_number};
}

const std::vector<std::string>& scalar_names() {
  static const std::vector<std::string> names = {
      "porosity_initial", "coordination_initial", "mechanical_coordination_initial", "case_I_share_initial",
      "case_II_share_initial", "case_III_share_initial", "peak_deviatoric_stress", "final_axial_stress",
      "final_mean_stress", "final_porosity", "final_volumetric_strain", "final_case_I_share", "final_case_II_share",
      "final_case_III_share", "max_inertial_number"};
  return names;
}

std::vector<std::pair<std::string, double>> realisation_scalars(const std::vector<LabRecord>& records) {
  std::vector<std::pair<std::string, double>> out;
  if (records.empty()) return out;
  const LabRecord& prep = records.front();  // end of the isotropic stage
  out.push_back({"porosity_initial", prep.porosity});
  out.push_back({"coordination_initial", prep.coordination.mean});
  out.push_back({"mechanical_coordination_initial", prep.coordination.mechanical});
  out.push_back({"case_I_share_initial", prep.cases.share[0]});
  out.push_back({"case_II_share_initial", prep.cases.share[1]});
  out.push_back({"case_III_share_initial", prep.cases.share[2]});
  const LabRecord& last = records.back();
  double peak_q = -1e300;
  for (const LabRecord& r : records) {
    const Mat3& s = r.stress_contacts;
    peak_q = std::max(peak_q, s(2, 2) - 0.5 * (s(0, 0) + s(1, 1)));
  }
  const Mat3& s = last.stress_contacts;
  out.push_back({"peak_deviatoric_stress", peak_q});
  out.push_back({"final_axial_stress", s(2, 2)});
  out.push_back({"final_mean_stress", s.trace() / 3.0});
  out.push_back({"final_porosity", last.porosity});
  out.push_back({"final_volumetric_strain", last.volumetric_strain});
  out.push_back({"final_case_I_share", last.cases.share[0]});
  out.push_back({"final_case_II_share", last.cases.share[1]});
  out.push_back({"final_case_III_share", last.cases.share[2]});
  double max_i = 0.0;
  for (const LabRecord& r : records) max_i = std::max(max_i, r.inertial_number);
  out.push_back({"max_inertial_number", max_i});
  return out;
}

ResultStore::ResultStore(const std::string& path, const StudySpec& spec, const std::vector<StudyCase>& cases,
                         bool start_new) {
  if (start_new) {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + std::string(suffix));
  }
  db_ = std::make_unique<sql::Database>(path);
  db_->exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;");
  {
    sql::Statement v(*db_, "PRAGMA user_version");
    v.step();
    const auto version = v.column_int(0);
    if (version != 0 && version != kSchemaVersion)
      throw InputError(path + ": schema version " + std::to_string(version) + ", this sdem writes " +
                       std::to_string(kSchemaVersion) + "; use another --db or --new");
  }
  db_->exec(kSchema);
  db_->exec("PRAGMA user_version = " + std::to_string(kSchemaVersion));
  const std::string text = to_json(spec).dump();
  sql::Statement q(*db_, "SELECT spec FROM study WHERE id = 1");
  if (q.step()) {
    if (q.column_text(0) != text)
      throw InputError(path + ": this database holds the results of a different study (the stored normalised "
                              "study differs from " + spec.name + "); give another --db, or --new to replace it");
    return;
  }
  sql::Transaction t(*db_);
  sql::Statement ins(*db_, "INSERT INTO study VALUES (1, ?, ?, ?, ?, ?)");
  ins.bind(1, spec.name).bind(2, text).bind(3, hash_text(text)).bind(4, std::string(SDEM_VERSION)).bind(5, now_utc()).run();
  sql::Statement c(*db_, "INSERT INTO cases VALUES (?, ?)");
  for (const StudyCase& sc : cases) c.bind(1, sc.index).bind(2, sc.parameters.dump()).run();
  t.commit();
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
    const auto& names = record_quantities();
    for (std::size_t i = 0; i < result->records.size(); ++i) {
      const LabRecord& r = result->records[i];
      const std::vector<double> values = record_values(r);
      for (std::size_t q = 0; q < names.size(); ++q)
        rec.bind(1, case_index).bind(2, replicate).bind(3, static_cast<int>(i)).bind(4, r.stage_index)
            .bind(5, r.nominal_strain).bind(6, names[q]).bind(7, values[q]).run();
      for (std::size_t b = 0; b < r.cases.bin_count.size(); ++b)
        hist.bind(1, case_index).bind(2, replicate).bind(3, static_cast<int>(i)).bind(4, static_cast<int>(b))
            .bind(5, r.cases.bin_min + b * r.cases.bin_width).bind(6, r.cases.bin_min + (b + 1) * r.cases.bin_width)
            .bind(7, static_cast<std::int64_t>(r.cases.bin_count[b])).bind(8, r.cases.bin_mean_force[b]).run();
      if (crash == writes_ && i == result->records.size() / 2) std::_Exit(9);  // test: killed mid-transaction
    }
    sql::Statement sc(*db_, "INSERT INTO scalars VALUES (?, ?, ?, ?)");
    for (const auto& [name, value] : realisation_scalars(result->records))
      sc.bind(1, case_index).bind(2, replicate).bind(3, name).bind(4, value).run();
  }
  std::uint64_t steps = 0;
  if (result)
    for (const StageSummary& s : result->stages) steps += s.steps;
  sql::Statement st(*db_, "INSERT INTO realisations VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
  st.bind(1, case_index).bind(2, replicate).bind(3, std::string(result ? "done" : "failed"));
  if (result) st.bind_null(4);
  else st.bind(4, error);
  st.bind(5, static_cast<std::int64_t>(seed)).bind(6, seconds).bind(7, static_cast<std::int64_t>(steps)).bind(8, now_utc()).run();
  t.commit();
}

std::unique_ptr<sql::Database> open_results(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such database");
  auto db = std::make_unique<sql::Database>(path, true);
  sql::Statement v(*db, "PRAGMA user_version");
  v.step();
  const auto version = v.column_int(0);
  if (version == 1)
    throw InputError(path + ": schema version 1 (an older sdem: records keyed by stage name, strain per stage); this "
                            "sdem reads version " + std::to_string(kSchemaVersion) +
                     " and would misread it: run the study again into a new database (sdem run STUDY --new)");
  if (version != kSchemaVersion)
    throw InputError(path + ": not an sdem database of schema version " + std::to_string(kSchemaVersion) +
                     " (user_version " + std::to_string(version) + ")");
  return db;
}

}  // namespace sdem
