#pragma once
/// The report's HTML: a page being written, its tables, and its style sheet (inline: the page is
/// one self-contained file).
#include <sstream>
#include <string>
#include <vector>

namespace sdem {

struct Page {
  std::ostringstream html;
  int tables = 0;
  void table_open(const std::string& cls, const std::vector<std::string>& head, const std::string& attrs = "") {
    ++tables;
    html << "<table class=\"" << cls << "\"" << attrs << "><thead><tr>";
    for (const std::string& h : head) html << "<th>" << h << "</th>";
    html << "</tr></thead><tbody>\n";
  }
  void table_close() { html << "</tbody></table>\n"; }
  void row(const std::vector<std::string>& cells) {
    html << "<tr>";
    for (const std::string& c : cells) html << "<td>" << c << "</td>";
    html << "</tr>\n";
  }
};

/// A number as a table cell: 6 significant digits, an en dash when undefined (NaN).
std::string number_cell(double v);

/// "[lower, upper]" of number_cell values.
std::string interval_cell(double lower, double upper);

/// The page's CSS.
extern const char* const kReportStyle;

}  // namespace sdem
