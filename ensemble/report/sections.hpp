#pragma once
/// The sections of the report's page, in order: head and navigation, the study and its cases,
/// provenance and failures, the per-case summary, the figures (bands, case shares, histograms),
/// the paired comparisons, the footer.
#include "ensemble/report/collect.hpp"
#include "ensemble/report/page.hpp"
#include "ensemble/report/plots.hpp"

namespace sdem {

/// The summary table's cases at most (the first case and the next ones); more continue in tables of their own.
inline constexpr std::size_t kSummaryCasesPerTable = 4;

void write_report_head(Page& page, const ReportData& d, const ReportPlots& p);
void write_study_section(Page& page, const ReportData& d, const ReportPlots& p);
void write_provenance_section(Page& page, const ReportData& d, const ReportPlots& p);
void write_summary_section(Page& page, const ReportData& d, const ReportPlots& p);
void write_figure_sections(Page& page, const ReportData& d, const ReportPlots& p);
void write_report_footer(Page& page, const ReportData& d, const ReportPlots& p);

}  // namespace sdem
