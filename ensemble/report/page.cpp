#include "ensemble/report/page.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/report/report.hpp"

#include <cmath>

namespace sdem {

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string inline_svg(const std::string& svg, const std::string& prefix, const std::string& title) {
  const auto start = svg.find("<svg");
  if (start == std::string::npos) throw RunFailure("report: gnuplot wrote no SVG element");
  std::string s = svg.substr(start);
  const auto replace_all = [&s](const std::string& from, const std::string& to) {
    for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
      s.replace(at, from.size(), to);
  };
  for (const char* q : {"'", "\""}) {
    replace_all(std::string("id=") + q, std::string("id=") + q + prefix);
    replace_all(std::string("href=") + q + "#", std::string("href=") + q + "#" + prefix);
  }
  replace_all("url(#", "url(#" + prefix);
  const auto t0 = s.find("<title>"), t1 = s.find("</title>");
  if (t0 != std::string::npos && t1 != std::string::npos && t0 < t1)
    s.replace(t0 + 7, t1 - (t0 + 7), html_escape(title));
  return s;
}

std::string interval_cell(double lower, double upper) {
  std::string out = "[";  // appended: GCC 12 warns falsely on "[" + ... + "]"
  out += number_cell(lower);
  out += ", ";
  out += number_cell(upper);
  out += ']';
  return out;
}

std::string number_cell(double v) {
  if (std::isnan(v)) return "&ndash;";
  return html_escape(format_text("%.6g", v));
}

const char* const kReportStyle = R"CSS(
:root { --fg: #1d232b; --muted: #5b6572; --line: #d6dbe1; --head: #eef1f4; --accent: #1f5fa8; }
* { box-sizing: border-box; }
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif; color: var(--fg); margin: 0 auto;
       max-width: 1100px; padding: 1.5rem 1.25rem 4rem; }
h1 { font-size: 1.7rem; margin: 0 0 .3rem; }
h2 { font-size: 1.3rem; margin: 2.4rem 0 .6rem; padding-bottom: .2rem; border-bottom: 2px solid var(--line); }
h3 { font-size: 1.05rem; margin: 1.4rem 0 .4rem; }
p, li { max-width: 60rem; }
.muted { color: var(--muted); }
nav ul { display: flex; flex-wrap: wrap; gap: .3rem 1.2rem; padding: 0; list-style: none; }
nav a, a { color: var(--accent); text-decoration: none; }
table { border-collapse: collapse; margin: .4rem 0 1rem; font-size: .88rem; font-variant-numeric: tabular-nums; }
th, td { border: 1px solid var(--line); padding: .22rem .5rem; text-align: left; vertical-align: top; }
th { background: var(--head); font-weight: 600; }
td.num, th.num { text-align: right; }
tbody tr:nth-child(even) { background: #f8f9fb; }
code, pre { font: .82rem/1.4 ui-monospace, "DejaVu Sans Mono", monospace; }
pre { background: #f4f6f8; border: 1px solid var(--line); padding: .7rem; overflow: auto; max-height: 32rem; }
details { margin: .5rem 0 1rem; }
summary { cursor: pointer; color: var(--accent); }
figure.plot { margin: .6rem 0 1.6rem; }
figure.plot svg { width: 100%; max-width: 900px; height: auto; border: 1px solid var(--line); }
figcaption { color: var(--muted); font-size: .85rem; max-width: 900px; }
.excludes { font-weight: 600; }
footer { margin-top: 3rem; color: var(--muted); font-size: .82rem; }
)CSS";

}  // namespace sdem
