#pragma once
/// The report's first step: everything the page shows, read from the database once and computed
/// with the functions `summary`, `bands` and `compare` use (the same data structures).
#include "ensemble/report/report.hpp"
#include "ensemble/report/trends.hpp"
#include "ensemble/stats/bands.hpp"
#include "ensemble/stats/stats.hpp"
#include "ensemble/stats/summary.hpp"
#include "ensemble/store/queries.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace sdem {

/// One paired comparison row: a scalar's B - A over the replicates both cases have.
struct PairedScalar {
  std::string name;
  SampleStats stats;
};

struct ReportData {
  ReportOptions options;
  StoredStudy study;
  nlohmann::json spec;    ///< the normalised study
  nlohmann::json labels;  ///< its "labels" (names.hpp), {} when it has none
  std::map<int, CaseInfo> cases;
  std::vector<std::string> present;  ///< recorded quantities the database holds, in record_quantities() order
  std::vector<std::string> plotted;  ///< those with a band plot
  StudySummary summary;
  std::vector<FailedRealisation> failures;
  std::map<std::string, BandSet> bands;  ///< of the plotted quantities and the case shares
  bool have_shares = false;              ///< case_I/II/III_share are all recorded
  /// The delta/sigma histograms at each realisation's first [0] and last [1] record, per case.
  std::array<std::map<int, std::vector<std::pair<double, double>>>, 2> histograms;
  /// Per case after the first: its scalars' paired differences against the first case.
  std::map<int, std::vector<PairedScalar>> paired;
  std::vector<ReportTrend> trends;  ///< every scalar against every numeric parameter the cases vary
  int level_percent = 95;
  std::string band_name;  ///< "95 % mean band"
};

/// case_I_share, case_II_share, case_III_share: the report's plots of the law's cases.
inline const std::vector<std::string>& case_share_quantities() {
  static const std::vector<std::string> q = {"case_I_share", "case_II_share", "case_III_share"};
  return q;
}

/// InputError for a database that is not sdem's, a bad level or an unknown or absent quantity.
ReportData collect_report(const ReportOptions& options);

}  // namespace sdem
