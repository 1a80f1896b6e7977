#pragma once
/// `sdem summary`: per case, realisations done / failed (with a warning that failures can bias
/// the intervals), the stopping rule's outcome when the study has one, and for each
/// per-realisation scalar the mean, standard deviation and confidence interval of the mean
/// (Student t; undefined for one realisation). The report shows the same StudySummary.
#include "ensemble/stats/completeness.hpp"
#include "ensemble/stats/components.hpp"
#include "ensemble/stats/stats.hpp"
#include "ensemble/stats/stopping.hpp"
#include "ensemble/store/queries.hpp"
#include "ensemble/store/runs.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <tuple>
#include <vector>

namespace sdem {

struct ScalarSummary {
  std::string name;
  SampleStats stats;
};

struct CaseSummary {
  int case_index = 0;
  CaseInfo info;
  std::vector<FailedRealisation> failures;
  std::optional<StoppingState> stopping;  ///< when the study has a stopping rule
  std::vector<ScalarSummary> scalars;     ///< the scalars this case has, in name order
  std::vector<StageCost> costs;           ///< steps and seconds of each stage (empty: not recorded)
  /// With a nested replication: each scalar's variance components, in name order, and each
  /// recorded quantity's along its curve (stage, x, components), by quantity.
  std::vector<std::pair<std::string, VarianceComponents>> components;
  std::map<std::string, std::vector<std::tuple<int, double, VarianceComponents>>> curve_components;
};

struct StudySummary {
  double level = 0.95;
  std::vector<CaseSummary> cases;  ///< by case index
  std::vector<RunRecord> runs;     ///< the runs table
  DatabaseScope scope;             ///< a shard's own database, a merge missing a shard
  int packings = 0, draws = 0;     ///< the study's replication (0: none)
};

/// Every scalar of every case, in replicate order: case -> name -> values (queries.hpp, load_scalars).
using ScalarValues = std::map<int, std::map<std::string, std::vector<double>>>;

/// The summary at confidence `level` of a database's cases, scalars, failures, stopping states
/// (empty without a stopping rule) and runs.
StudySummary summarise(const std::map<int, CaseInfo>& cases, const ScalarValues& scalars,
                       const std::vector<FailedRealisation>& failed, const std::map<int, StoppingState>& stopping,
                       std::vector<RunRecord> runs, double level, const std::vector<StageCost>& costs = {});
/// The warnings a summary gives (failed realisations, a case of one realisation), a line each.
std::vector<std::string> summary_warnings(const StudySummary& summary);
/// [{"case", "parameters", "done", "failed", "scalars": {name: {"n", "mean", "sd", "lower",
/// "upper"}}, "failures", "stopping"?, "stages": [{"stage", "type", "n", "mean_steps",
/// "mean_seconds", "max_seconds", "total_seconds"}]}], null where undefined.
nlohmann::json summary_json(const StudySummary& summary);

/// As `sdem summary` prints it: format "table", "csv" or "json"; the warnings to `warnings`.
void write_summary(const StudySummary& summary, const std::string& format, std::ostream& out, std::ostream& warnings);

}  // namespace sdem
