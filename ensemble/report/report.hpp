#pragma once
/// `sdem report`: one self-contained HTML page of a study's database, to open offline, share and
/// archive. Inline CSS and SVG only (no script, no external resource): the study and its cases,
/// the provenance (`runs` table, failures), the per-case summary (the numbers of `sdem summary`),
/// band plots of every recorded quantity with all cases overlaid, the contact shares of the
/// law's cases I/II/III along strain, the delta/sigma histograms at the start and the end, the
/// trends over the swept parameters (trends.hpp), and the paired comparisons against the first case. Plots are drawn by
/// gnuplot's svg terminal.
#include "ensemble/stats/bands.hpp"

#include <string>
#include <vector>

namespace sdem {

struct ReportOptions {
  std::string database;
  std::string out;                      ///< the HTML file (written whole, then moved into place)
  std::vector<std::string> quantities;  ///< band plots of these; empty: every recorded quantity there is
  double level = 0.95;
  BandKind kind = BandKind::mean;
  int threads = 0;  ///< gnuplot processes at once (0: all cores); the page does not depend on it
};

struct ReportOutcome {
  int plots = 0;   ///< SVG figures in the page
  int tables = 0;  ///< HTML tables in the page
};

/// Writes the page; InputError for a database that is not sdem's or an unknown quantity,
/// RunFailure when gnuplot fails. Nothing is left at `out` unless the whole page was written.
ReportOutcome write_report(const ReportOptions& options);

/// Text as HTML character data or attribute value: & < > " ' escaped.
std::string html_escape(const std::string& text);
/// gnuplot's SVG made fit to sit inline in an HTML page: the XML prologue dropped, every id (and
/// every reference to one) prefixed with `prefix`, so that several plots in one page do not share
/// ids; the SVG title set to `title`.
std::string inline_svg(const std::string& svg, const std::string& prefix, const std::string& title);

}  // namespace sdem
