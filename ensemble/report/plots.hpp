#pragma once
/// The report's second step: its figures from the collected data (band plots per quantity, the
/// case shares per case, the delta/sigma histograms), drawn by gnuplot's svg terminal in parallel.
#include "ensemble/report/collect.hpp"

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace sdem {

/// A plot to draw: data and a script builder; the result is the SVG.
struct PlotJob {
  std::string anchor;  ///< id of its figure
  std::string title;
  std::string caption;
  std::string quantity;  ///< data-quantity attribute ("" for none)
  std::string data;
  std::function<std::string(const std::string&, const std::string&)> script;
  std::string svg;
};

struct ReportPlots {
  std::vector<PlotJob> jobs;
  std::map<std::string, std::size_t> band_job;  ///< quantity -> its band plot
  std::vector<std::size_t> share_jobs;          ///< one per case
  std::vector<std::size_t> histogram_jobs;      ///< start, end
  std::vector<std::size_t> trend_jobs;          ///< one per ReportData::trends, in order
};

/// Every figure of the page, drawn (`d` must outlive the result: the scripts refer to its bands).
ReportPlots draw_report_plots(const ReportData& d);

}  // namespace sdem
