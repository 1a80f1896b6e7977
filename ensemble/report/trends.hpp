#pragma once
/// The report's trends (docs/STATISTICS.md, "Trends"): per swept or designed numeric parameter,
/// every scalar against it (the paper's Fig. 14, with intervals; for a design the fitted response
/// and its band), and the trend of the case shares as a table (the paper's Table 4, with
/// intervals). Computed by `sdem trend`'s code (ensemble/stats/trend.hpp).
#include "ensemble/report/page.hpp"
#include "ensemble/stats/trend.hpp"
#include "ensemble/store/sqlite.hpp"

#include <string>
#include <vector>

namespace sdem {

struct ReportData;
struct ReportPlots;

struct ReportTrend {
  std::string pointer, scalar;
  Trend trend;
};

/// Every (parameter, scalar) trend of the database: the parameters that take two or more numeric
/// values over the cases, the scalars the summary has.
std::vector<ReportTrend> collect_trends(sql::Database& db, const ReportData& d);
/// One figure per trend (PlotJob anchors "trend-<n>").
void add_trend_plots(const ReportData& d, ReportPlots& p);
/// The section: per parameter the case-share table, then the figures.
void write_trend_section(Page& page, const ReportData& d, const ReportPlots& p);

}  // namespace sdem
