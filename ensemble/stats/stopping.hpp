#pragma once
/// The stopping rule of a study (docs/STUDY.md, "stopping") evaluated on a case's stored
/// realisations, and `sdem plan`: how many realisations a target half-width needs, from a pilot
/// database. docs/STATISTICS.md.
#include "ensemble/store/sqlite.hpp"
#include "ensemble/study/study.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <ostream>
#include <string>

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

StoppingState evaluate_stopping(sql::Database& db, const StoppingRule& rule, int minimum, int case_index);
/// Every case's state when the database's study has a stopping rule; empty otherwise.
std::map<int, StoppingState> stopping_states(sql::Database& db);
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
void write_plan(const PlanOptions& options, std::ostream& out);

}  // namespace sdem
