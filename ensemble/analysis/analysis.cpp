#include "ensemble/analysis/analysis.hpp"

#include "engine/core/error.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/store/inspect.hpp"
#include "ensemble/store/queries.hpp"
#include "ensemble/store/runs.hpp"
#include "ensemble/study/reader.hpp"

#include <nlohmann/json.hpp>

namespace sdem {
namespace {

// A scalar's values of one case, in replicate order.
std::vector<double> scalar_values(sql::Database& db, const std::string& name, int case_index) {
  const auto by_case = load_scalar(db, name, case_index);  // kept: a loop over a temporary's element dangles
  std::vector<double> v;
  if (const auto it = by_case.find(case_index); it != by_case.end())
    for (const auto& [replicate, value] : it->second) v.push_back(value);
  return v;
}

// The stopping rule's (or plan's) inputs of one case: the criterion blocks of a recorded quantity,
// or a scalar's values.
struct CaseValues {
  std::vector<CurveBlock> blocks;
  std::vector<double> scalar;
};
CaseValues case_values(sql::Database& db, const std::string& quantity, int case_index) {
  CaseValues v;
  if (find_record_quantity(quantity))
    v.blocks = criterion_blocks(load_curves(db, quantity, case_index));
  else
    v.scalar = scalar_values(db, quantity, case_index);
  return v;
}

}  // namespace

BandSet compute_bands(const std::string& db_path, const std::string& quantity, double level, BandKind kind,
                      std::optional<int> stage) {
  check_record_quantity(quantity);
  check_level(level);
  auto db = open_results(db_path);
  if (stage) {
    const int stages =
        static_cast<int>(nlohmann::json::parse(read_stored_study(*db, db_path).spec).at("stages").size());
    if (*stage < 0 || *stage >= stages)
      throw InputError("--stage: must be in [0, " + std::to_string(stages - 1) +
                       "], an index of the study's stages (got " + std::to_string(*stage) + ")");
  }
  DatabaseScope scope;
  const std::map<int, CaseInfo> cases = case_status(*db, &scope);
  BandSet bands = make_bands(quantity, level, kind, cases, load_curves(*db, quantity), stage);
  bands.scope = scope;
  return bands;
}

PairedComparison paired_differences(sql::Database& db, const std::string& quantity, int case_a, int case_b,
                                    double level) {
  check_level(level);
  const bool curve = find_record_quantity(quantity) != nullptr;
  PairedValues v;
  if (curve) {
    for (int c : {case_a, case_b})
      for (const CurveBlock& b : load_curves(db, quantity, c))
        for (std::size_t j = 0; j < b.x.size(); ++j)
          for (const auto& [r, value] : b.values[j]) v[{b.stage, b.x[j]}][c][r] = value;
  } else {
    const auto by_case = load_scalar(db, quantity);
    if (by_case.empty())
      throw InputError("--quantity: '" + quantity +
                       "' is neither a recorded quantity nor a scalar of this database "
                       "(docs/DATABASE.md lists them)");
    for (int c : {case_a, case_b})
      if (const auto it = by_case.find(c); it != by_case.end()) v[{0, 0.0}][c] = it->second;
  }
  return paired_differences(v, case_a, case_b, level, curve);
}

void write_comparison(const std::string& db_path, const std::string& quantity, int case_a, int case_b, double level,
                      std::ostream& out) {
  check_level(level);
  auto db = open_results(db_path);
  const auto cases = case_info(*db);
  for (int c : {case_a, case_b})
    if (!cases.count(c))
      throw InputError("--case: no case " + std::to_string(c) + " in " + db_path + " (its cases are 0 to " +
                       std::to_string(cases.empty() ? -1 : cases.rbegin()->first) + ")");
  write_comparison(paired_differences(*db, quantity, case_a, case_b, level), out);
}

StoppingState evaluate_stopping(sql::Database& db, const StoppingRule& rule, int minimum, int case_index) {
  const CaseValues v = case_values(db, rule.quantity, case_index);
  return evaluate_stopping(rule, minimum, case_index, case_counts(db, case_index), v.blocks, v.scalar);
}

std::map<int, StoppingState> stopping_states(sql::Database& db) {
  std::map<int, StoppingState> out;
  std::vector<std::string> errors;
  const StudySpec spec = parse_study(nlohmann::json::parse(read_stored_study(db, "the database").spec), errors);
  if (!errors.empty() || !spec.stopping) return out;
  for (const auto& [c, info] : case_info(db)) out[c] = evaluate_stopping(db, *spec.stopping, spec.realisations, c);
  return out;
}

std::map<int, CaseInfo> case_status(sql::Database& db, DatabaseScope* scope,
                                    const std::map<int, StoppingState>* stopping) {
  std::map<int, CaseInfo> cases = case_info(db);
  std::vector<std::string> errors;
  const StudySpec spec = parse_study(nlohmann::json::parse(read_stored_study(db, "the database").spec), errors);
  DatabaseScope s;
  if (errors.empty()) {
    const std::optional<int> max = spec.stopping ? std::optional<int>(spec.stopping->max_realisations) : std::nullopt;
    fill_completeness(cases, spec.realisations, max, stored_realisations(db), read_runs(db),
                      stopping ? *stopping : stopping_states(db), s);
  }
  if (scope) *scope = s;
  return cases;
}

namespace {

// With a nested replication (the stored study's "replication"), each case's variance components:
// of every scalar, and (with_curves: only JSON shows them) of every recorded quantity at every grid point.
void add_components(sql::Database& db, StudySummary& s, bool with_curves) {
  const nlohmann::json study = nlohmann::json::parse(read_stored_study(db, "the database").spec);
  if (!study.contains("replication")) return;
  s.packings = study["replication"].value("packings", 0);
  s.draws = study["replication"].value("roughness_draws", 0);
  if (s.packings < 1 || s.draws < 1) {
    s.packings = 0;
    return;
  }
  const std::set<std::string> quantities = with_curves ? stored_quantities(db) : std::set<std::string>{};
  for (CaseSummary& c : s.cases) {
    for (const ScalarSummary& v : c.scalars) {
      const auto by_case = load_scalar(db, v.name, c.case_index);
      const auto it = by_case.find(c.case_index);
      c.components.emplace_back(
          v.name, components_by_replicate(it == by_case.end() ? std::map<int, double>{} : it->second, s.packings,
                                          s.draws, s.level));
    }
    for (const std::string& q : quantities)
      for (const CurveBlock& b : load_curves(db, q, c.case_index))
        for (std::size_t i = 0; i < b.x.size(); ++i) {
          std::map<int, double> by_replicate;
          for (const auto& [r, value] : b.values[i]) by_replicate[r] = value;
          c.curve_components[q].emplace_back(b.stage, b.x[i],
                                             components_by_replicate(by_replicate, s.packings, s.draws, s.level));
        }
  }
}

}  // namespace

nlohmann::json study_labels(const std::string& db_path) {
  auto db = open_results(db_path);
  return nlohmann::json::parse(read_stored_study(*db, db_path).spec).value("labels", nlohmann::json::object());
}

StudySummary summarise(sql::Database& db, double level, bool curve_components) {
  check_level(level);
  DatabaseScope scope;
  const std::map<int, StoppingState> stopping = stopping_states(db);  // once: it loads every case's curves
  const std::map<int, CaseInfo> cases = case_status(db, &scope, &stopping);
  StudySummary s =
      summarise(cases, load_scalars(db), load_failures(db), stopping, read_runs(db), level, load_stage_costs(db));
  s.scope = scope;
  add_components(db, s, curve_components);
  return s;
}

void write_summary(const std::string& db_path, const std::string& format, std::ostream& out, std::ostream& warnings,
                   double level) {
  if (format != "table" && format != "csv" && format != "json")
    throw InputError("--format: must be table, csv or json (got " + format + ")");
  check_level(level);
  auto db = open_results(db_path);
  write_summary(summarise(*db, level, format == "json"), format, out, warnings);
}

void write_plan(const PlanOptions& o, std::ostream& out) {
  check_plan_options(o);
  auto db = open_results(o.database);
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& [c, info] : case_info(*db)) {
    const CaseValues v = case_values(*db, o.quantity, c);
    rows.push_back(plan_row(o, c, info, mean_realisation_seconds(*db, c), v.blocks, v.scalar));
  }
  write_plan_rows(o, rows, out);
}

}  // namespace sdem
