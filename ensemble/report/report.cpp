#include "ensemble/report/report.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/process.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/run/provenance.hpp"
#include "ensemble/stats/compare.hpp"
#include "ensemble/stats/plot.hpp"
#include "ensemble/stats/summary.hpp"
#include "ensemble/store/store.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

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

namespace {

constexpr const char* kSvgTerminal = "svg size 900,540 dynamic noenhanced font 'sans,12' background '#ffffff'";

// The families the band plots are grouped in: each quantity's `family`, in the order of
// record_quantities().
struct Family {
  std::string title;
  std::vector<std::string> quantities;
};
std::vector<Family> families() {
  std::vector<Family> f;
  for (const RecordQuantity& q : record_quantities()) {
    auto it = std::find_if(f.begin(), f.end(), [&](const Family& x) { return x.title == q.family; });
    if (it == f.end()) it = f.insert(f.end(), Family{q.family, {}});
    it->quantities.push_back(q.name);
  }
  return f;
}

std::string number(double v) {
  if (std::isnan(v)) return "&ndash;";
  return html_escape(format_text("%.6g", v));
}

std::string json_cell(const nlohmann::json& v) { return v.is_null() ? "&ndash;" : number(v.get<double>()); }

// A plot to draw: data and a script builder; the result is the SVG.
struct PlotJob {
  std::string anchor;  // id of its figure
  std::string title;
  std::string caption;
  std::string quantity;  // data-quantity attribute ("" for none)
  std::string data;
  std::function<std::string(const std::string&, const std::string&)> script;
  std::string svg;
};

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

const char* kStyle = R"CSS(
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

}  // namespace

ReportOutcome write_report(const ReportOptions& o) {
  check_level(o.level);
  if (o.threads < 0) throw InputError("--threads: must be >= 0 (0 = all cores)");
  auto db = open_results(o.database);
  // The study as it was stored, and what the database holds.
  std::string name, spec_text, created;
  {
    sql::Statement q(*db, "SELECT name, spec, created FROM study WHERE id = 1");
    if (!q.step()) throw InputError(o.database + ": holds no study");
    name = q.column_text(0);
    spec_text = upgrade_stored_study(q.column_text(1));
    created = q.column_text(2);
  }
  const nlohmann::json spec = nlohmann::json::parse(spec_text);
  const std::map<int, CaseInfo> cases = case_info(*db);
  std::vector<std::string> present;  // recorded quantities in the database, in record_quantities() order
  {
    std::set<std::string> in_db;
    sql::Statement q(*db, "SELECT DISTINCT quantity FROM records");
    while (q.step()) in_db.insert(q.column_text(0));
    for (const RecordQuantity& q : record_quantities())
      if (in_db.count(q.name)) present.push_back(q.name);
  }
  std::vector<std::string> plotted = present;
  if (!o.quantities.empty()) {
    plotted.clear();
    for (const std::string& q : o.quantities) {
      check_record_quantity(q);
      if (std::find(present.begin(), present.end(), q) == present.end())
        throw InputError("--quantity: " + q + " is not recorded in " + o.database +
                         " (a quantity of another kind of stage?); leave --quantity out for every quantity there is");
      if (std::find(plotted.begin(), plotted.end(), q) == plotted.end()) plotted.push_back(q);
    }
  }
  // The summary's own numbers.
  std::ostringstream summary_json, summary_warnings;
  write_summary(o.database, "json", summary_json, summary_warnings, o.level);
  const nlohmann::json summary = nlohmann::json::parse(summary_json.str());
  const std::vector<RunRecord> runs = read_runs(*db);
  std::set<std::string> stored_scalars;  // the scalars any case has, from the summary
  for (const nlohmann::json& jc : summary)
    for (const auto& item : jc.at("scalars").items()) stored_scalars.insert(item.key());
  const int level_percent = static_cast<int>(std::lround(100.0 * o.level));
  const std::string band_name = std::to_string(level_percent) + " % " + to_string(o.kind) + " band";

  // ---- the plots, drawn in parallel -------------------------------------------------------
  std::vector<PlotJob> jobs;
  std::map<std::string, std::size_t> band_job;  // quantity -> job
  std::map<std::string, BandSet> band_sets;     // each quantity's bands, computed once
  const auto bands_of = [&](const std::string& q) -> const BandSet& {
    auto it = band_sets.find(q);
    if (it == band_sets.end()) it = band_sets.emplace(q, compute_bands(o.database, q, o.level, o.kind)).first;
    return it->second;
  };
  for (const std::string& q : plotted) {
    const BandSet& bands = bands_of(q);
    PlotJob j;
    j.anchor = "band-" + q;
    j.quantity = q;
    j.title = q + ": mean and " + band_name + " per case";
    j.caption = q + " [" + quantity_unit(q) +
                "] along the axial strain since the first loading stage; per case the mean " + "line and its " +
                band_name + " (docs/STATISTICS.md).";
    j.data = band_plot_data(bands);
    j.script = [b = &bands](const std::string& data, const std::string& out) {  // band_sets outlives the jobs
      return band_plot_script(*b, data, out, kSvgTerminal);
    };
    band_job[q] = jobs.size();
    jobs.push_back(std::move(j));
  }
  // Case shares I/II/III per case, one plot each.
  std::vector<std::size_t> share_jobs;
  const std::vector<std::string> shares = {"case_I_share", "case_II_share", "case_III_share"};
  const bool have_shares = std::all_of(shares.begin(), shares.end(), [&](const std::string& q) {
    return std::find(present.begin(), present.end(), q) != present.end();
  });
  if (have_shares) {
    std::vector<const BandSet*> sets;
    for (const std::string& q : shares) sets.push_back(&bands_of(q));
    for (const auto& [c, info] : cases) {
      std::string data;
      std::vector<PlotSeries> series;
      for (std::size_t k = 0; k < shares.size(); ++k) {
        std::vector<const BandBlock*> blocks;
        for (const BandBlock& b : sets[k]->blocks)
          if (b.case_index == c) blocks.push_back(&b);
        if (blocks.empty()) continue;
        if (!data.empty()) data += "\n\n";
        data += curve_data(blocks);
        series.push_back({std::string("case ") + (k == 0 ? "I" : k == 1 ? "II" : "III"), static_cast<int>(k) + 1});
      }
      if (series.empty()) continue;
      PlotJob j;
      j.anchor = "shares-case-" + std::to_string(c);
      j.title = "case " + std::to_string(c) + " " + info.parameters + ": share of the contacts in the law's cases";
      j.caption = "Case " + std::to_string(c) + " " + info.parameters +
                  ": the share of the pairs within reach in case I, II and III of the rough law (docs/PHYSICS.md), " +
                  "mean and " + band_name + ".";
      j.data = data;
      PlotText text{j.title, "axial strain since the first loading stage [-]", "share of the contacts [-]"};
      j.script = [text, series](const std::string& d, const std::string& out) {
        return band_series_script(text, series, d, out, kSvgTerminal);
      };
      share_jobs.push_back(jobs.size());
      jobs.push_back(std::move(j));
    }
  }
  // delta/sigma histograms at each realisation's first and last record, summed over replicates.
  std::vector<std::size_t> histogram_jobs;
  for (const bool last : {false, true}) {
    std::map<int, std::vector<std::pair<double, double>>> per_case;  // case -> (bin centre, count)
    sql::Statement q(
        *db, std::string("SELECT h.case_index, (h.lower + h.upper) / 2, SUM(h.count) FROM histograms h "
                         "JOIN (SELECT case_index, replicate, MIN(record_index) AS first, MAX(record_index) AS "
                         "last FROM histograms GROUP BY case_index, replicate) e "
                         "ON e.case_index = h.case_index AND e.replicate = h.replicate AND h.record_index = e.") +
                 (last ? "last" : "first") + " GROUP BY h.case_index, h.bin ORDER BY h.case_index, h.bin");
    while (q.step()) per_case[static_cast<int>(q.column_int(0))].emplace_back(q.column_double(1), q.column_double(2));
    if (per_case.empty()) continue;
    std::ostringstream d;
    d.precision(10);
    std::vector<std::pair<std::string, int>> series;
    for (const auto& [c, bins] : per_case) {
      double total = 0.0;
      for (const auto& b : bins) total += b.second;
      if (total <= 0.0) continue;  // smooth spheres (sigma = 0): no delta / sigma
      if (!series.empty()) d << "\n\n";
      for (const auto& [x, count] : bins) d << x << ' ' << (total > 0 ? count / total : 0.0) << '\n';
      const auto info = cases.find(c);
      series.emplace_back("case " + std::to_string(c) + (info != cases.end() ? " " + info->second.parameters : ""),
                          c + 1);
    }
    if (series.empty()) continue;
    PlotJob j;
    j.anchor = last ? "histogram-end" : "histogram-start";
    j.title = std::string("delta / sigma of the pairs within reach, ") +
              (last ? "at each realisation's last record" : "at each realisation's first record");
    j.caption = std::string("The distribution of delta / sigma (overlap over the pair's roughness; negative: a gap) ") +
                (last ? "at the last record" : "at the first record (the end of the preparation)") +
                " of every realisation, each case's replicates together, as a share of its pairs; cases of smooth "
                "spheres (sigma = 0) have none.";
    j.data = d.str();
    j.script = [series, title = j.title](const std::string& data, const std::string& out) {
      std::ostringstream g;
      g << "set terminal " << kSvgTerminal << "\nset output " << gnuplot_quote(out)
        << "\nset grid\nset key top left box opaque\nset xlabel 'delta / sigma [-]'\nset ylabel 'share of the pairs "
           "[-]'\nset title "
        << gnuplot_quote(title) << "\nplot ";
      for (std::size_t i = 0; i < series.size(); ++i)
        g << (i ? ", " : "") << gnuplot_quote(data) << " index " << i << " using 1:2 with histeps lw 2 lc "
          << series[i].second << " title " << gnuplot_quote(series[i].first);
      g << "\n";
      return g.str();
    };
    histogram_jobs.push_back(jobs.size());
    jobs.push_back(std::move(j));
  }
  {
    tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t i) {
        PlotJob& j = jobs[i];
        std::string prefix = "p";  // appended, not "p" + ...: GCC 12's -Wstringop-overflow false positive
        prefix += std::to_string(i);
        prefix += '_';
        j.svg = inline_svg(run_gnuplot(j.data, j.script, ".svg"), prefix, j.title);
      });
    });
  }
  const auto figure = [&](Page& page, const PlotJob& j) {
    page.html << "<figure class=\"plot\" id=\"" << html_escape(j.anchor) << "\"";
    if (!j.quantity.empty()) page.html << " data-quantity=\"" << html_escape(j.quantity) << "\"";
    page.html << ">\n" << j.svg << "\n<figcaption>" << html_escape(j.caption) << "</figcaption></figure>\n";
  };

  // ---- the page ------------------------------------------------------------------------
  Page page;
  std::ostringstream& h = page.html;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<meta name=\"generator\" content=\"" << html_escape(version_line()) << "\">\n"
    << "<title>sdem report: " << html_escape(name) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n";
  h << "<header>\n<h1>" << html_escape(name) << "</h1>\n";
  if (spec.contains("notes") && spec["notes"].is_string() && !spec["notes"].get<std::string>().empty())
    h << "<p class=\"notes\">" << html_escape(spec["notes"].get<std::string>()) << "</p>\n";
  int done = 0, failed = 0;
  for (const auto& [c, info] : cases) {
    done += info.done;
    failed += info.failed;
  }
  h << "<p class=\"muted\">Database <code>" << html_escape(o.database) << "</code>, created " << html_escape(created)
    << "; " << cases.size() << " case(s), " << done << " realisation(s) done, " << failed << " failed. Report written "
    << html_escape(now_utc()) << " by " << html_escape(version_line()) << ".</p>\n</header>\n";
  h << "<nav><ul><li><a href=\"#study\">Study</a></li><li><a href=\"#provenance\">Provenance</a></li>"
    << "<li><a href=\"#summary\">Summary</a></li><li><a href=\"#bands\">Bands</a></li>";
  if (!share_jobs.empty()) h << "<li><a href=\"#shares\">Cases I/II/III</a></li>";
  if (!histogram_jobs.empty()) h << "<li><a href=\"#histograms\">delta/sigma</a></li>";
  if (cases.size() >= 2) h << "<li><a href=\"#paired\">Paired comparisons</a></li>";
  h << "</ul></nav>\n";

  // Study.
  h << "<section id=\"study\">\n<h2>Study</h2>\n";
  h << "<p>Seed " << html_escape(spec.value("seed", nlohmann::json()).dump()) << "; "
    << html_escape(spec.value("realisations", nlohmann::json()).dump()) << " realisation(s) per case"
    << (spec.contains("stopping") && !spec["stopping"].is_null() ? " (a stopping rule: /stopping)" : "") << "; "
    << (spec.value("paired", true) ? "paired: replicate r draws the same sizes, positions and roughness in every case"
                                   : "not paired")
    << ". Stages:";
  if (spec.contains("stages") && spec["stages"].is_array())
    for (std::size_t i = 0; i < spec["stages"].size(); ++i)
      h << (i ? ", " : " ") << i << " " << html_escape(spec["stages"][i].value("type", std::string("?")));
  h << ".</p>\n";
  page.table_open("cases", {"case", "parameters", "done", "failed"});
  for (const auto& [c, info] : cases)
    page.row({std::to_string(c), "<code>" + html_escape(info.parameters) + "</code>", std::to_string(info.done),
              std::to_string(info.failed)});
  page.table_close();
  h << "<details><summary>The normalised study (JSON, as stored in the database)</summary>\n<pre>"
    << html_escape(spec.dump(2)) << "</pre></details>\n</section>\n";

  // Provenance.
  h << "<section id=\"provenance\">\n<h2>Provenance</h2>\n";
  if (runs.empty()) {
    h << "<p>No runs recorded: a database written before sdem kept its <code>runs</code> table.</p>\n";
  } else {
    h << "<p>Every <code>sdem run</code> and <code>sdem merge</code> that wrote to this database (the "
         "<code>runs</code> table; merged shards' rows name the shard they came from).</p>\n";
    page.table_open("runs", {"#", "kind", "started (UTC)", "ended (UTC)", "exit", "threads", "shard", "machine",
                             "build", "command"});
    for (const RunRecord& r : runs)
      page.row({std::to_string(r.id), html_escape(r.kind), html_escape(r.started),
                r.ended.empty() ? "&ndash;" : html_escape(r.ended), html_escape(describe_exit(r)),
                std::to_string(r.threads), r.shard.empty() ? "&ndash;" : html_escape(r.shard),
                html_escape(r.host + " (" + r.cpu + ", " + std::to_string(r.cores) + " cores)") +
                    (r.source.empty() ? "" : "<br><span class=\"muted\">from " + html_escape(r.source) + "</span>"),
                "<code>" + html_escape(r.sdem_version) + "</code>", "<code>" + html_escape(r.command) + "</code>"});
    page.table_close();
  }
  {
    sql::Statement q(*db,
                     "SELECT case_index, replicate, error, finished FROM realisations WHERE status = 'failed' "
                     "ORDER BY case_index, replicate");
    std::vector<std::vector<std::string>> rows;
    while (q.step())
      rows.push_back({std::to_string(q.column_int(0)), std::to_string(q.column_int(1)), html_escape(q.column_text(2)),
                      html_escape(q.column_text(3))});
    h << "<h3>Failed realisations</h3>\n";
    if (rows.empty()) {
      h << "<p>None.</p>\n";
    } else {
      page.table_open("failures", {"case", "replicate", "reason", "finished (UTC)"});
      for (const auto& r : rows) page.row(r);
      page.table_close();
    }
  }
  h << "</section>\n";

  // Summary.
  h << "<section id=\"summary\">\n<h2>Summary per case</h2>\n<p>Per-realisation scalars: mean, standard deviation "
       "and the "
    << level_percent << " % Student-t interval of the mean, as <code>sdem summary</code> gives them.</p>\n";
  for (const std::string& w : [&] {
         std::vector<std::string> lines;
         std::istringstream in(summary_warnings.str());
         for (std::string line; std::getline(in, line);)
           if (!line.empty()) lines.push_back(line);
         return lines;
       }())
    h << "<p class=\"muted\">" << html_escape(w) << "</p>\n";
  for (const nlohmann::json& jc : summary) {
    const int c = jc.at("case").get<int>();
    h << "<h3 id=\"summary-case-" << c << "\">Case " << c << " <code>" << html_escape(jc.at("parameters").dump())
      << "</code>: " << jc.at("done").get<int>() << " done, " << jc.at("failed").get<int>() << " failed</h3>\n";
    if (jc.contains("stopping"))
      h << "<p class=\"muted\">Stopping rule: " << html_escape(jc["stopping"].dump()) << "</p>\n";
    if (jc.at("scalars").empty()) {
      h << "<p>No realisation of this case is done.</p>\n";
      continue;
    }
    page.table_open("summary", {"scalar", "n", "mean", "sd", std::to_string(level_percent) + " % CI of the mean"},
                    " data-case=\"" + std::to_string(c) + "\"");
    for (const ScalarQuantity& scalar : scalar_quantities()) {
      const std::string& s = scalar.name;
      if (!jc.at("scalars").contains(s)) continue;
      const nlohmann::json& v = jc["scalars"][s];
      const bool defined = !v.at("lower").is_null();
      page.row({html_escape(s), std::to_string(v.at("n").get<int>()), json_cell(v.at("mean")), json_cell(v.at("sd")),
                defined ? "[" + json_cell(v["lower"]) + ", " + json_cell(v["upper"]) + "]" : "undefined (n = 1)"});
    }
    page.table_close();
  }
  h << "</section>\n";

  // Bands.
  h << "<section id=\"bands\">\n<h2>Bands along strain</h2>\n<p>Each plot: per case the mean and its " << band_name
    << " along the axial strain since the first loading stage, all cases overlaid; the stages are joined into one "
       "curve, each leg drawn in its direction of travel.</p>\n";
  if (band_job.empty()) h << "<p>No recorded quantities: no realisation of this database is done.</p>\n";
  for (const Family& f : families()) {
    bool any = false;
    for (const std::string& q : f.quantities)
      if (band_job.count(q)) any = true;
    if (!any) continue;
    h << "<h3>" << html_escape(f.title) << "</h3>\n";
    for (const std::string& q : f.quantities)
      if (band_job.count(q)) figure(page, jobs[band_job[q]]);
  }
  h << "</section>\n";
  if (!share_jobs.empty()) {
    h << "<section id=\"shares\">\n<h2>Contacts in the law's cases I, II and III along strain</h2>\n";
    for (std::size_t i : share_jobs) figure(page, jobs[i]);
    h << "</section>\n";
  }
  if (!histogram_jobs.empty()) {
    h << "<section id=\"histograms\">\n<h2>delta / sigma at the start and the end</h2>\n";
    for (std::size_t i : histogram_jobs) figure(page, jobs[i]);
    h << "</section>\n";
  }

  // Paired comparisons against the first case.
  if (cases.size() >= 2) {
    const int first = cases.begin()->first;
    h << "<section id=\"paired\">\n<h2>Paired comparisons against case " << first << "</h2>\n";
    if (!spec.value("paired", true)) {
      h << "<p>This study is not paired (<code>\"paired\": false</code>): replicates of different cases are "
           "independent, so the differences are not paired; compare the cases' intervals in the summary.</p>\n";
    } else {
      h << "<p>Per scalar the mean of B &minus; A over the replicates both cases have, and the " << level_percent
        << " % Student-t interval of that mean (<code>sdem compare</code>); <span class=\"excludes\">bold</span>: the "
           "interval excludes 0.</p>\n";
      for (const auto& [b, info] : cases) {
        if (b == first) continue;
        h << "<h3>Case " << b << " <code>" << html_escape(info.parameters) << "</code> &minus; case " << first
          << "</h3>\n";
        std::vector<std::vector<std::string>> rows;
        for (const ScalarQuantity& scalar : scalar_quantities()) {
          const std::string& s = scalar.name;
          if (!stored_scalars.count(s)) continue;
          const PairedComparison p = paired_differences(*db, s, first, b, o.level);
          if (p.points.empty() || p.points.front().stats.n == 0) continue;
          const SampleStats& st = p.points.front().stats;
          const bool defined = st.n >= 2 && !std::isnan(st.lower);
          const bool excludes = defined && (st.lower > 0.0 || st.upper < 0.0);
          const std::string ci = defined ? "[" + number(st.lower) + ", " + number(st.upper) + "]" : "undefined";
          rows.push_back({html_escape(s), std::to_string(st.n), number(st.mean), number(st.sd),
                          excludes ? "<span class=\"excludes\">" + ci + "</span>" : ci});
        }
        if (rows.empty()) {
          h << "<p>No replicate is done in both cases.</p>\n";
          continue;
        }
        page.table_open("paired", {"scalar", "n", "mean difference", "sd", std::to_string(level_percent) + " % CI"},
                        " data-case=\"" + std::to_string(b) + "\"");
        for (const auto& r : rows) page.row(r);
        page.table_close();
      }
    }
    h << "</section>\n";
  }
  h << "<footer>Written by " << html_escape(version_line()) << ". One self-contained file: no scripts, no external "
    << "resources. The numbers come from the database; docs/STATISTICS.md says how the intervals and bands are "
       "made.</footer>\n</body>\n</html>\n";

  write_file_whole(o.out, h.str());  // whole or nothing
  return {static_cast<int>(jobs.size()), page.tables};
}

}  // namespace sdem
