#pragma once
/// The stopping rule of a study (docs/STUDY.md, "stopping") evaluated on a case's stored
/// realisations, and `sdem plan`: how many realisations a target half-width needs, from a pilot
/// database. docs/STATISTICS.md.
#include "ensemble/store/queries.hpp"
#include "ensemble/study/study.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace sdem {

/// Where a case stands against the study's stopping rule.
struct StoppingState {
  int case_index = 0;
  int done = 0;
  int failed = 0;
  double half_width = 0.0;  ///< widest half-width over the quantity's points; NaN for n < 2
  double target = 0.0;      ///< target half-width (absolute, or relative x largest |mean|)
  int stage = -1;           ///< stage of the widest point (-1 for a scalar)
  double x = 0.0;           ///< its grid point
  bool met = false;         ///< n >= the minimum and half_width <= target
  bool exhausted = false;   ///< done + failed reached max_realisations without meeting it
  bool stopped() const noexcept { return met || exhausted; }
};

/// The blocks a curve criterion looks at: the loading stages (stage >= 1); the isotropic point
/// only when the study has no loading stage.
std::vector<CurveBlock> criterion_blocks(std::vector<CurveBlock> all);
/// A case against the rule: its counts, and the quantity's criterion blocks (a recorded quantity)
/// or its values in replicate order (a scalar); `minimum` is the study's realisations.
StoppingState evaluate_stopping(const StoppingRule& rule, int minimum, int case_index, const CaseInfo& counts,
                                const std::vector<CurveBlock>& blocks, const std::vector<double>& scalar);
std::string describe(const StoppingState& s);
nlohmann::json to_json(const StoppingState& s);

struct PlanOptions {
  std::string database;
  std::string quantity;
  double half_width = 0.0;           ///< absolute target (0: relative)
  double relative_half_width = 0.0;  ///< fraction of the largest |mean|
  std::string kind = "mean";         ///< mean or simultaneous
  double level = 0.95;
  std::string format = "table";  ///< table or json
};
/// InputError for options `plan` cannot work with.
void check_plan_options(const PlanOptions& options);
/// One case's row: {"case", "stage", "x", "n", "sd", "critical_value", "n_needed", "cpu_seconds"},
/// from its counts, the mean seconds of a done realisation, and the quantity's criterion blocks
/// (a recorded quantity) or values (a scalar).
nlohmann::json plan_row(const PlanOptions& options, int case_index, const CaseInfo& info, double seconds,
                        const std::vector<CurveBlock>& blocks, const std::vector<double>& scalar);
/// The rows as a table or JSON (options.format).
void write_plan_rows(const PlanOptions& options, const nlohmann::json& rows, std::ostream& out);

}  // namespace sdem
