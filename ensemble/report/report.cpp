// sdem report: collect (the data, once) -> plots (drawn in parallel) -> sections -> one file.
#include "ensemble/report/report.hpp"

#include "ensemble/io/text.hpp"
#include "ensemble/report/collect.hpp"
#include "ensemble/report/page.hpp"
#include "ensemble/report/plots.hpp"
#include "ensemble/report/sections.hpp"
#include "ensemble/report/trends.hpp"

namespace sdem {

ReportOutcome write_report(const ReportOptions& o) {
  const ReportData d = collect_report(o);
  const ReportPlots p = draw_report_plots(d);
  Page page;
  for (const auto section : {write_report_head, write_study_section, write_provenance_section, write_summary_section,
                             write_figure_sections, write_trend_section, write_report_footer})
    section(page, d, p);
  write_file_whole(o.out, page.html.str());  // whole or nothing
  return {static_cast<int>(p.jobs.size()), page.tables};
}

}  // namespace sdem
