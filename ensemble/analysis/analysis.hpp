#pragma once
/// The statistics of a results database: each function reads what it needs through the store's
/// queries (ensemble/store/queries.hpp) and computes with ensemble/stats/, which holds no I/O. What
/// the commands, the report and the scheduler's stopping decisions call.
#include "ensemble/stats/bands.hpp"
#include "ensemble/stats/compare.hpp"
#include "ensemble/stats/completeness.hpp"
#include "ensemble/stats/stopping.hpp"
#include "ensemble/stats/summary.hpp"
#include "ensemble/store/sqlite.hpp"
#include "ensemble/study/study.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <optional>
#include <ostream>
#include <string>

namespace sdem {

/// Bands of every case (and stage; only `stage` when given) of the database at `db_path`.
BandSet compute_bands(const std::string& db_path, const std::string& quantity, double level, BandKind kind,
                      std::optional<int> stage = std::nullopt);

/// The paired differences B - A; InputError for a quantity that is neither recorded nor a scalar.
PairedComparison paired_differences(sql::Database& db, const std::string& quantity, int case_a, int case_b,
                                    double level);
/// `sdem compare`: InputError for a case the database does not have.
void write_comparison(const std::string& db_path, const std::string& quantity, int case_a, int case_b, double level,
                      std::ostream& out);

/// A case against the study's stopping rule, from its stored realisations.
StoppingState evaluate_stopping(sql::Database& db, const StoppingRule& rule, int minimum, int case_index);
/// Every case's state when the database's study has a stopping rule; empty otherwise.
std::map<int, StoppingState> stopping_states(sql::Database& db);

/// case_info with what the stored study asks of each case in this database (completeness.hpp),
/// and the database's scope (a shard's own, a merge missing a shard).
/// `stopping`: the stopping states when the caller has them (stopping_states), else evaluated here.
std::map<int, CaseInfo> case_status(sql::Database& db, DatabaseScope* scope,
                                    const std::map<int, StoppingState>* stopping = nullptr);

/// The stored study's "labels" (the names of its swept values; {} when it has none).
nlohmann::json study_labels(const std::string& db_path);

/// The summary of a database's results at confidence `level`; `curve_components`: also the variance
/// components of every recorded quantity at every grid point (what `summary --format json` shows).
StudySummary summarise(sql::Database& db, double level, bool curve_components = false);
/// `sdem summary`.
void write_summary(const std::string& db_path, const std::string& format, std::ostream& out, std::ostream& warnings,
                   double level = 0.95);

/// `sdem plan`: per case of a pilot database the realisations a target half-width needs.
void write_plan(const PlanOptions& options, std::ostream& out);

}  // namespace sdem
