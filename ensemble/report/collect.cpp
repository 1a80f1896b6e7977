#include "ensemble/report/collect.hpp"

#include "engine/core/error.hpp"
#include "ensemble/analysis/analysis.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/store/inspect.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace sdem {
namespace {

// The quantities with a band plot: every recorded one there is, or those asked for.
std::vector<std::string> plotted_quantities(const ReportOptions& o, const std::vector<std::string>& present) {
  if (o.quantities.empty()) return present;
  std::vector<std::string> plotted;
  for (const std::string& q : o.quantities) {
    check_record_quantity(q);
    if (std::find(present.begin(), present.end(), q) == present.end())
      throw InputError("--quantity: " + q + " is not recorded in " + o.database +
                       " (a quantity of another kind of stage?); leave --quantity out for every quantity there is");
    if (std::find(plotted.begin(), plotted.end(), q) == plotted.end()) plotted.push_back(q);
  }
  return plotted;
}

// Per case after the first, each scalar any case has: B - A against the first case.
std::map<int, std::vector<PairedScalar>> paired_scalars(sql::Database& db, const ReportData& d) {
  std::map<int, std::vector<PairedScalar>> out;
  if (d.cases.size() < 2 || !d.spec.value("paired", true)) return out;
  std::set<std::string> stored;  // the scalars any case has
  for (const CaseSummary& c : d.summary.cases)
    for (const ScalarSummary& s : c.scalars) stored.insert(s.name);
  const int first = d.cases.begin()->first;
  for (const auto& [b, info] : d.cases) {
    if (b == first) continue;
    std::vector<PairedScalar>& rows = out[b];
    for (const ScalarQuantity& scalar : scalar_quantities()) {
      if (!stored.count(scalar.name)) continue;
      const PairedComparison p = paired_differences(db, scalar.name, first, b, d.options.level);
      if (p.points.empty() || p.points.front().stats.n == 0) continue;
      rows.push_back({scalar.name, p.points.front().stats});
    }
  }
  return out;
}

}  // namespace

ReportData collect_report(const ReportOptions& o) {
  check_level(o.level);
  if (o.threads < 0) throw InputError("--threads: must be >= 0 (0 = all cores)");
  auto db = open_results(o.database);
  ReportData d;
  d.options = o;
  d.study = read_stored_study(*db, o.database);
  d.spec = nlohmann::json::parse(d.study.spec);
  d.labels = d.spec.value("labels", nlohmann::json::object());
  d.cases = case_status(*db, nullptr);
  const std::set<std::string> in_db = stored_quantities(*db);
  for (const RecordQuantity& q : record_quantities())
    if (in_db.count(q.name)) d.present.push_back(q.name);
  d.plotted = plotted_quantities(o, d.present);
  d.summary = summarise(*db, o.level);
  d.failures = load_failures(*db);
  d.have_shares = std::all_of(case_share_quantities().begin(), case_share_quantities().end(),
                              [&](const std::string& q) { return in_db.count(q); });
  std::vector<std::string> banded = d.plotted;
  if (d.have_shares) banded.insert(banded.end(), case_share_quantities().begin(), case_share_quantities().end());
  for (const std::string& q : banded)
    if (!d.bands.count(q)) d.bands.emplace(q, compute_bands(o.database, q, o.level, o.kind));
  d.histograms = {end_histograms(*db, false), end_histograms(*db, true)};
  d.paired = paired_scalars(*db, d);
  d.level_percent = static_cast<int>(std::lround(100.0 * o.level));
  d.trends = collect_trends(*db, d);
  d.band_name = std::to_string(d.level_percent) + " % " + to_string(o.kind) + " band";
  return d;
}

}  // namespace sdem
