// The report's third step: the page's sections, from the collected data and the drawn figures.
#include "ensemble/report/sections.hpp"

#include "ensemble/io/provenance.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/report/names.hpp"
#include "ensemble/report/report.hpp"

#include <algorithm>
#include <cmath>

namespace sdem {
namespace {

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

void figure(Page& page, const PlotJob& j) {
  page.html << "<figure class=\"plot\" id=\"" << html_escape(j.anchor) << "\"";
  if (!j.quantity.empty()) page.html << " data-quantity=\"" << html_escape(j.quantity) << "\"";
  page.html << ">\n" << j.svg << "\n<figcaption>" << html_escape(j.caption) << "</figcaption></figure>\n";
}

}  // namespace

void write_report_head(Page& page, const ReportData& d, const ReportPlots& p) {
  std::ostringstream& h = page.html;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<meta name=\"generator\" content=\"" << html_escape(version_line()) << "\">\n"
    << "<title>sdem report: " << html_escape(d.study.name) << "</title>\n<style>" << kReportStyle
    << "</style>\n</head>\n<body>\n";
  h << "<header>\n<h1>" << html_escape(d.study.name) << "</h1>\n";
  if (d.spec.contains("notes") && d.spec["notes"].is_string() && !d.spec["notes"].get<std::string>().empty())
    h << "<p class=\"notes\">" << html_escape(d.spec["notes"].get<std::string>()) << "</p>\n";
  int done = 0, failed = 0;
  for (const auto& [c, info] : d.cases) {
    done += info.done;
    failed += info.failed;
  }
  h << "<p class=\"muted\">Database <code>" << html_escape(d.options.database) << "</code>, created "
    << html_escape(d.study.created) << "; " << d.cases.size() << " case(s), " << done << " realisation(s) done, "
    << failed << " failed. Report written " << html_escape(now_utc()) << " by " << html_escape(version_line())
    << ".</p>\n</header>\n";
  h << "<nav><ul><li><a href=\"#study\">Study</a></li><li><a href=\"#provenance\">Provenance</a></li>"
    << "<li><a href=\"#summary\">Summary</a></li><li><a href=\"#bands\">Bands</a></li>";
  if (!p.share_jobs.empty()) h << "<li><a href=\"#shares\">Cases I/II/III</a></li>";
  if (!p.histogram_jobs.empty()) h << "<li><a href=\"#histograms\">delta/sigma</a></li>";
  if (!d.trends.empty()) h << "<li><a href=\"#trends\">Trends</a></li>";
  h << "</ul></nav>\n";
}

void write_study_section(Page& page, const ReportData& d, const ReportPlots& /*plots*/) {
  std::ostringstream& h = page.html;
  // Study.
  h << "<section id=\"study\">\n<h2>Study</h2>\n";
  h << "<p>Seed " << html_escape(d.spec.value("seed", nlohmann::json()).dump()) << "; "
    << html_escape(d.spec.value("realisations", nlohmann::json()).dump()) << " realisation(s) per case"
    << (d.spec.contains("stopping") && !d.spec["stopping"].is_null() ? " (a stopping rule: /stopping)" : "") << "; "
    << (d.spec.value("paired", true) ? "paired: replicate r draws the same sizes, positions and roughness in every case"
                                     : "not paired")
    << ". Stages:";
  if (d.spec.contains("stages") && d.spec["stages"].is_array())
    for (std::size_t i = 0; i < d.spec["stages"].size(); ++i)
      h << (i ? ", " : " ") << i << " " << html_escape(d.spec["stages"][i].value("type", std::string("?")));
  h << ".</p>\n";
  page.table_open("cases", {"case", "name", "parameters", "done", "failed"});
  for (const auto& [c, info] : d.cases)
    page.row({std::to_string(c), html_escape(case_name(nlohmann::json::parse(info.parameters), d.labels)),
              "<code>" + html_escape(info.parameters) + "</code>", std::to_string(info.done),
              std::to_string(info.failed)});
  page.table_close();
  h << "<details><summary>The normalised study (JSON, as stored in the database)</summary>\n<pre>"
    << html_escape(d.spec.dump(2)) << "</pre></details>\n</section>\n";
}

void write_provenance_section(Page& page, const ReportData& d, const ReportPlots& /*plots*/) {
  std::ostringstream& h = page.html;
  // Provenance.
  h << "<section id=\"provenance\">\n<h2>Provenance</h2>\n";
  const std::vector<RunRecord>& runs = d.summary.runs;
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
  // Where the time went: per case and stage, what a realisation cost (the stage_costs table).
  h << "<h3 id=\"costs\">Where the time went</h3>\n";
  bool any_cost = false;
  for (const CaseSummary& cs : d.summary.cases) any_cost = any_cost || !cs.costs.empty();
  if (!any_cost) {
    h << "<p>Not recorded: a database written before sdem kept its <code>stage_costs</code> table.</p>\n";
  } else {
    h << "<p>Per case and stage, over its done realisations: the mean steps and wall-clock seconds of one "
         "realisation, the slowest, and the stage's share of a realisation's time.</p>\n";
    page.table_open("costs", {"case", "stage", "n", "mean steps", "mean s", "max s", "share"});
    for (const CaseSummary& cs : d.summary.cases) {
      double total = 0.0;
      for (const StageCost& k : cs.costs) total += k.mean_seconds;
      for (const StageCost& k : cs.costs)
        page.row({std::to_string(cs.case_index), std::to_string(k.stage) + " " + html_escape(k.type),
                  std::to_string(k.n), format_text("%.0f", k.mean_steps), number_cell(k.mean_seconds),
                  number_cell(k.max_seconds),
                  format_text("%.1f %%", total > 0.0 ? 100.0 * k.mean_seconds / total : 0.0)});
    }
    page.table_close();
  }
  {
    std::vector<std::vector<std::string>> rows;
    for (const FailedRealisation& f : d.failures)
      rows.push_back(
          {std::to_string(f.case_index), std::to_string(f.replicate), html_escape(f.error), html_escape(f.finished)});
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
}

namespace {

// A nested replication's variance components of each scalar (docs/STATISTICS.md).
void write_components_table(Page& page, const ReportData& d, const CaseSummary& cs) {
  if (d.summary.packings == 0 || cs.components.empty()) return;
  page.html << "<p>Case " << cs.case_index << " ("
            << html_escape(case_name(nlohmann::json::parse(cs.info.parameters), d.labels)) << "): variance components, "
            << d.summary.packings << " packings x " << d.summary.draws
            << " roughness draws (one-way nested random effects, ANOVA estimates; " << d.level_percent
            << " % intervals: exact within a packing, modified large-sample between packings).</p>\n";
  page.table_open("components",
                  {"scalar", "between packings", "interval", "within a packing", "interval", "share between"},
                  " data-case=\"" + std::to_string(cs.case_index) + "\"");
  for (const auto& [name, v] : cs.components) {
    if (!v.defined) {
      page.row({html_escape(name), "undefined", "", "", "", ""});
      continue;
    }
    page.row({html_escape(name), number_cell(v.between) + (v.between_truncated ? " (a negative estimate: 0)" : ""),
              interval_cell(v.between_lower, v.between_upper), number_cell(v.within),
              v.within_zero ? "exactly 0: every draw the same" : interval_cell(v.within_lower, v.within_upper),
              number_cell(v.between_share())});
  }
  page.table_close();
}

}  // namespace

// A case's mean and interval as one cell: "mean [lower, upper]", and what the interval is.
// Values shown divided by `k` (a stress in kPa or MPa: axis_unit).
std::string mean_cell(const SampleStats& st, double k) {
  if (st.n == 0) return "&ndash;";
  std::string cell = number_cell(st.mean / k) + " ";
  if (std::isnan(st.lower)) return cell + "(n = 1)";
  if (st.sd == 0.0) return cell + "(in every realisation)";
  return cell + interval_cell(st.lower / k, st.upper / k) + (st.clipped ? " (clipped)" : "");
}

void write_summary_section(Page& page, const ReportData& d, const ReportPlots& /*plots*/) {
  std::ostringstream& h = page.html;
  const bool paired = d.spec.value("paired", true) && d.summary.cases.size() >= 2;
  h << "<section id=\"summary\">\n<h2>Summary</h2>\n<p>Per-realisation scalars, one column per case: the mean and "
       "the "
    << d.level_percent << " % Student-t interval of the mean, as <code>sdem summary</code> gives them"
    << (paired ? std::string(", and beside each case after the first the paired difference against the first case "
                             "over the replicates both have, with its interval (<code>sdem compare</code>; "
                             "<span class=\"excludes\">bold</span>: the interval excludes 0)")
               : std::string(d.summary.cases.size() >= 2 ? "; the study is not paired, so no paired differences" : ""))
    << ". At most " << kSummaryCasesPerTable << " cases per table; more cases continue in further tables, each "
    << "with the first case again.</p>\n";
  for (const std::string& w : summary_warnings(d.summary)) h << "<p class=\"muted\">" << html_escape(w) << "</p>\n";
  h << "<ul class=\"cases\">\n";
  for (const CaseSummary& cs : d.summary.cases) {
    h << "<li id=\"summary-case-" << cs.case_index << "\">case " << cs.case_index << ", <strong>"
      << html_escape(case_name(nlohmann::json::parse(cs.info.parameters), d.labels))
      << "</strong>: " << html_escape(describe_counts(cs.info));
    if (!cs.info.absent.empty()) h << "; absent: " << html_escape(describe_absent(cs.info, d.summary.scope.shards, 50));
    if (cs.stopping) h << "; stopping rule: " << html_escape(to_json(*cs.stopping).dump());
    h << "</li>\n";
  }
  h << "</ul>\n";
  std::vector<const CaseSummary*> with_results;
  for (const CaseSummary& cs : d.summary.cases)
    if (!cs.scalars.empty()) with_results.push_back(&cs);
  if (with_results.empty()) h << "<p>No realisation of any case is done.</p>\n";
  const CaseSummary* first = with_results.empty() ? nullptr : with_results.front();
  for (std::size_t start = 1; first && (start < with_results.size() || start == 1);
       start += kSummaryCasesPerTable - 1) {
    std::vector<const CaseSummary*> shown = {first};
    for (std::size_t i = start; i < with_results.size() && shown.size() < kSummaryCasesPerTable; ++i)
      shown.push_back(with_results[i]);
    std::vector<std::string> head = {"scalar"};
    std::string ids;
    for (const CaseSummary* cs : shown) {
      const std::string name = html_escape(case_name(nlohmann::json::parse(cs->info.parameters), d.labels));
      head.push_back(name + " <span class=\"muted\">(case " + std::to_string(cs->case_index) + ")</span>");
      if (paired && cs != first) head.push_back("&minus; case " + std::to_string(first->case_index));
      ids += (ids.empty() ? "" : ",") + std::to_string(cs->case_index);
    }
    page.table_open("summary", head, " data-cases=\"" + ids + "\"");
    for (const ScalarQuantity& scalar : scalar_quantities()) {  // in the declared order
      double largest = 0.0;                                     // a stress in the unit its values call for
      for (const CaseSummary* cs : shown)
        for (const ScalarSummary& x : cs->scalars)
          if (x.name == scalar.name && std::isfinite(x.stats.mean)) largest = std::max(largest, std::abs(x.stats.mean));
      const AxisUnit unit = axis_unit(scalar.unit, largest);
      const double k = unit.scale;
      std::vector<std::string> row = {html_escape(scalar.name) + " <span class=\"muted\">[" + html_escape(unit.unit) +
                                      "]</span>"};
      bool any = false;
      for (const CaseSummary* cs : shown) {
        const auto v = std::find_if(cs->scalars.begin(), cs->scalars.end(),
                                    [&](const ScalarSummary& x) { return x.name == scalar.name; });
        any = any || v != cs->scalars.end();
        row.push_back(v == cs->scalars.end() ? "&ndash;" : mean_cell(v->stats, k));
        if (!paired || cs == first) continue;
        const auto ps = d.paired.find(cs->case_index);
        const PairedScalar* p = nullptr;
        if (ps != d.paired.end())
          for (const PairedScalar& x : ps->second)
            if (x.name == scalar.name) p = &x;
        if (!p || p->stats.n < 2 || std::isnan(p->stats.lower)) {
          row.push_back(p ? number_cell(p->stats.mean / k) + " (n = " + std::to_string(p->stats.n) + ")" : "&ndash;");
          continue;
        }
        const std::string cell =
            number_cell(p->stats.mean / k) + " " + interval_cell(p->stats.lower / k, p->stats.upper / k);
        const bool excludes = p->stats.lower > 0.0 || p->stats.upper < 0.0;
        row.push_back(excludes ? "<span class=\"excludes\">" + cell + "</span>" : cell);
      }
      if (any) page.row(row);
    }
    page.table_close();
    if (start >= with_results.size()) break;
  }
  for (const CaseSummary& cs : d.summary.cases) write_components_table(page, d, cs);
  h << "</section>\n";
}

void write_figure_sections(Page& page, const ReportData& d, const ReportPlots& p) {
  std::ostringstream& h = page.html;
  // Bands.
  h << "<section id=\"bands\">\n<h2>Bands along strain</h2>\n<p>Each plot: per case the mean and its " << d.band_name
    << " along the axial strain since the first loading stage, all cases overlaid; the stages are joined into one "
       "curve, each leg drawn in its direction of travel.</p>\n";
  if (p.band_job.empty()) h << "<p>No recorded quantities: no realisation of this database is done.</p>\n";
  for (const Family& f : families()) {
    bool any = false;
    for (const std::string& q : f.quantities)
      if (p.band_job.count(q)) any = true;
    if (!any) continue;
    h << "<h3>" << html_escape(f.title) << "</h3>\n";
    for (const std::string& q : f.quantities)
      if (p.band_job.count(q)) figure(page, p.jobs[p.band_job.at(q)]);
  }
  h << "</section>\n";
  if (!p.share_jobs.empty()) {
    h << "<section id=\"shares\">\n<h2>Contacts in the law's cases I, II and III along strain</h2>\n";
    for (std::size_t i : p.share_jobs) figure(page, p.jobs[i]);
    h << "</section>\n";
  }
  if (!p.histogram_jobs.empty()) {
    h << "<section id=\"histograms\">\n<h2>delta / sigma at the start and the end</h2>\n";
    for (std::size_t i : p.histogram_jobs) figure(page, p.jobs[i]);
    h << "</section>\n";
  }
}

void write_report_footer(Page& page, const ReportData& /*data*/, const ReportPlots& /*plots*/) {
  std::ostringstream& h = page.html;
  h << "<footer>Written by " << html_escape(version_line()) << ". One self-contained file: no scripts, no external "
    << "resources. The numbers come from the database; docs/STATISTICS.md says how the intervals and bands are "
       "made.</footer>\n</body>\n</html>\n";
}

}  // namespace sdem
