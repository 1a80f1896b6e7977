#include "ensemble/store/queries.hpp"

#include "engine/core/error.hpp"
#include "ensemble/study/growth.hpp"
#include "ensemble/study/reader.hpp"

namespace sdem {

StoredStudy read_stored_study(sql::Database& db, const std::string& path) {
  sql::Statement q(db, "SELECT name, spec, created, physics FROM study WHERE id = 1");
  if (!q.step()) throw InputError(path + ": holds no study");
  StoredStudy s;
  s.name = q.column_text(0);
  s.spec = upgrade_stored_study(q.column_text(1));
  s.created = q.column_text(2);
  s.physics = static_cast<int>(q.column_int(3));
  return s;
}

std::map<int, CaseInfo> case_info(sql::Database& db) {
  std::map<int, CaseInfo> out;
  {
    sql::Statement q(db, "SELECT case_index, parameters FROM cases ORDER BY case_index");
    while (q.step()) out[static_cast<int>(q.column_int(0))].parameters = q.column_text(1);
  }
  sql::Statement q(db, "SELECT case_index, status, COUNT(*) FROM realisations GROUP BY case_index, status");
  while (q.step()) {
    CaseInfo& c = out[static_cast<int>(q.column_int(0))];
    (q.column_text(1) == "done" ? c.done : c.failed) = static_cast<int>(q.column_int(2));
  }
  return out;
}

std::vector<std::pair<int, nlohmann::json>> case_parameters(sql::Database& db) {
  std::vector<std::pair<int, nlohmann::json>> out;
  sql::Statement q(db, "SELECT case_index, parameters FROM cases ORDER BY case_index");
  while (q.step()) out.emplace_back(static_cast<int>(q.column_int(0)), nlohmann::json::parse(q.column_text(1)));
  return out;
}

std::vector<StudyCase> stored_cases(sql::Database& db) {
  std::vector<std::string> errors;
  const StudySpec spec = parse_study(nlohmann::json::parse(read_stored_study(db, "the database").spec), errors);
  if (!errors.empty()) return {};
  std::vector<StudyCase> cases = expand_cases(spec);
  keep_case_indices(cases, case_parameters(db));
  return cases;
}

CaseInfo case_counts(sql::Database& db, int case_index) {
  CaseInfo c;
  sql::Statement q(db, "SELECT status, COUNT(*) FROM realisations WHERE case_index = ? GROUP BY status");
  q.bind(1, case_index);
  while (q.step()) (q.column_text(0) == "done" ? c.done : c.failed) = static_cast<int>(q.column_int(1));
  return c;
}

std::vector<CurveBlock> load_curves(sql::Database& db, const std::string& quantity, int case_index) {
  // Records exist only for realisations that are done (a failed one stores none).
  sql::Statement q(db, std::string("SELECT case_index, stage, x, replicate, value FROM records WHERE quantity = ?") +
                           (case_index >= 0 ? " AND case_index = ?" : "") +
                           " ORDER BY case_index, stage, x, replicate");
  q.bind(1, quantity);
  if (case_index >= 0) q.bind(2, case_index);
  std::vector<CurveBlock> out;
  while (q.step()) {
    const int c = static_cast<int>(q.column_int(0)), s = static_cast<int>(q.column_int(1));
    const double x = q.column_double(2);
    if (out.empty() || out.back().case_index != c || out.back().stage != s) {
      out.emplace_back();
      out.back().case_index = c;
      out.back().stage = s;
    }
    CurveBlock& b = out.back();
    if (b.x.empty() || b.x.back() != x) {
      b.x.push_back(x);
      b.values.emplace_back();
    }
    const int r = static_cast<int>(q.column_int(3));
    if (!b.values.back().empty() && b.values.back().back().first == r)  // sdem writes one per grid point
      throw InputError(db.path() + ": a damaged database: replicate " + std::to_string(r) + " of case " +
                       std::to_string(c) + " has two records of " + quantity + " at stage " + std::to_string(s) +
                       ", x " + to_text(x) + "; run the study again into a new database (--new)");
    b.values.back().emplace_back(r, q.column_double(4));
  }
  return out;
}

std::map<int, std::map<int, double>> load_scalar(sql::Database& db, const std::string& name, int case_index) {
  std::map<int, std::map<int, double>> out;
  sql::Statement q(db, std::string("SELECT case_index, replicate, value FROM scalars WHERE name = ?") +
                           (case_index >= 0 ? " AND case_index = ?" : ""));
  q.bind(1, name);
  if (case_index >= 0) q.bind(2, case_index);
  while (q.step()) out[static_cast<int>(q.column_int(0))][static_cast<int>(q.column_int(1))] = q.column_double(2);
  return out;
}

std::map<int, std::map<std::string, std::vector<double>>> load_scalars(sql::Database& db) {
  std::map<int, std::map<std::string, std::vector<double>>> out;
  sql::Statement q(db, "SELECT case_index, name, value FROM scalars ORDER BY case_index, name, replicate");
  while (q.step()) out[static_cast<int>(q.column_int(0))][q.column_text(1)].push_back(q.column_double(2));
  return out;
}

std::vector<FailedRealisation> load_failures(sql::Database& db) {
  std::vector<FailedRealisation> out;
  sql::Statement q(db,
                   "SELECT case_index, replicate, error, finished FROM realisations WHERE status = 'failed' "
                   "ORDER BY case_index, replicate");
  while (q.step())
    out.push_back(
        {static_cast<int>(q.column_int(0)), static_cast<int>(q.column_int(1)), q.column_text(2), q.column_text(3)});
  return out;
}

std::set<std::pair<int, int>> stored_realisations(sql::Database& db) {
  std::set<std::pair<int, int>> out;
  sql::Statement q(db, "SELECT case_index, replicate FROM realisations");
  while (q.step()) out.insert({static_cast<int>(q.column_int(0)), static_cast<int>(q.column_int(1))});
  return out;
}

std::vector<RealisationRow> load_realisations(sql::Database& db) {
  std::vector<RealisationRow> out;
  sql::Statement q(db,
                   "SELECT case_index, replicate, status, seed, seconds, steps FROM realisations "
                   "ORDER BY case_index, replicate");
  while (q.step())
    out.push_back({static_cast<int>(q.column_int(0)), static_cast<int>(q.column_int(1)), q.column_text(2),
                   q.column_int(3), q.column_double(4), q.column_int(5)});
  return out;
}

std::map<std::pair<int, int>, std::map<std::string, double>> load_scalar_rows(sql::Database& db) {
  std::map<std::pair<int, int>, std::map<std::string, double>> out;
  sql::Statement q(db, "SELECT case_index, replicate, name, value FROM scalars");
  while (q.step())
    out[{static_cast<int>(q.column_int(0)), static_cast<int>(q.column_int(1))}][q.column_text(2)] = q.column_double(3);
  return out;
}

std::map<std::pair<int, int>, std::map<std::string, double>> load_records_at(sql::Database& db, int stage, double x) {
  std::map<std::pair<int, int>, std::map<std::string, double>> out;
  std::map<std::pair<int, int>, int> stage_of;  // the stage each realisation's values come from
  sql::Statement q(db, std::string("SELECT case_index, replicate, stage, quantity, value FROM records "
                                   "WHERE abs(x - ?1) <= 1e-9 * max(1.0, abs(?1))") +
                           (stage >= 0 ? " AND stage = ?2" : "") + " ORDER BY case_index, replicate, stage");
  q.bind(1, x);
  if (stage >= 0) q.bind(2, stage);
  while (q.step()) {
    const std::pair<int, int> key{static_cast<int>(q.column_int(0)), static_cast<int>(q.column_int(1))};
    const int s = static_cast<int>(q.column_int(2));
    const auto it = stage_of.try_emplace(key, s).first;
    if (it->second == s) out[key][q.column_text(3)] = q.column_double(4);
  }
  return out;
}

std::vector<StageCost> load_stage_costs(sql::Database& db) {
  std::vector<StageCost> out;
  if (!sql::has_table(db, "stage_costs")) return out;
  sql::Statement q(db,
                   "SELECT case_index, stage, MIN(type), COUNT(*), AVG(steps), AVG(seconds), MAX(seconds), "
                   "SUM(seconds) FROM stage_costs GROUP BY case_index, stage ORDER BY case_index, stage");
  while (q.step()) {
    StageCost c;
    c.case_index = static_cast<int>(q.column_int(0));
    c.stage = static_cast<int>(q.column_int(1));
    c.type = q.column_text(2);
    c.n = static_cast<int>(q.column_int(3));
    c.mean_steps = q.column_double(4);
    c.mean_seconds = q.column_double(5);
    c.max_seconds = q.column_double(6);
    c.total_seconds = q.column_double(7);
    out.push_back(std::move(c));
  }
  return out;
}

double mean_realisation_seconds(sql::Database& db, int case_index) {
  sql::Statement q(db, "SELECT AVG(seconds) FROM realisations WHERE case_index = ? AND status = 'done'");
  q.bind(1, case_index);
  return q.step() && !q.column_is_null(0) ? q.column_double(0) : 0.0;
}

std::set<std::string> stored_quantities(sql::Database& db) {
  std::set<std::string> out;
  sql::Statement q(db, "SELECT DISTINCT quantity FROM records");
  while (q.step()) out.insert(q.column_text(0));
  return out;
}

std::map<int, std::vector<std::pair<double, double>>> end_histograms(sql::Database& db, bool last) {
  std::map<int, std::vector<std::pair<double, double>>> out;
  sql::Statement q(db,
                   std::string("SELECT h.case_index, (h.lower + h.upper) / 2, SUM(h.count) FROM histograms h "
                               "JOIN (SELECT case_index, replicate, MIN(record_index) AS first, MAX(record_index) AS "
                               "last FROM histograms GROUP BY case_index, replicate) e "
                               "ON e.case_index = h.case_index AND e.replicate = h.replicate AND h.record_index = e.") +
                       (last ? "last" : "first") + " GROUP BY h.case_index, h.bin ORDER BY h.case_index, h.bin");
  while (q.step()) out[static_cast<int>(q.column_int(0))].emplace_back(q.column_double(1), q.column_double(2));
  return out;
}

}  // namespace sdem
