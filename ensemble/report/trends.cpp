#include "ensemble/report/trends.hpp"

#include "ensemble/io/process.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/report/band_plot.hpp"
#include "ensemble/report/collect.hpp"
#include "ensemble/report/names.hpp"
#include "ensemble/report/plots.hpp"
#include "ensemble/report/report.hpp"
#include "ensemble/store/queries.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace sdem {
namespace {

constexpr const char* kTrendTerminal = "svg size 720,440 dynamic noenhanced font 'sans,12' background '#ffffff'";

// The scalars of the paper's Table 4: the shares of the law's cases after preparation and at the end.
const std::vector<std::string>& share_scalars() {
  static const std::vector<std::string> s = {"case_I_share_initial", "case_II_share_initial", "case_III_share_initial",
                                             "final_case_I_share",   "final_case_II_share",   "final_case_III_share"};
  return s;
}

// The parameters that take two or more numeric values over the cases, in the order cases name them.
std::vector<std::string> trend_pointers(const std::map<int, nlohmann::json>& parameters) {
  std::vector<std::string> order;
  std::map<std::string, std::set<double>> values;
  std::set<std::string> non_numeric;
  for (const auto& [c, p] : parameters)
    for (const auto& [k, v] : p.items()) {
      if (!values.count(k) && !non_numeric.count(k)) order.push_back(k);
      if (v.is_number())
        values[k].insert(v.get<double>());
      else
        non_numeric.insert(k);
    }
  std::vector<std::string> out;
  for (const std::string& k : order)
    if (!non_numeric.count(k) && values[k].size() >= 2) out.push_back(k);
  return out;
}

std::string group_label(const nlohmann::json& parameters, const nlohmann::json& labels) {
  return parameters.empty() ? std::string("all cases") : case_name(parameters, labels);
}

}  // namespace

std::vector<ReportTrend> collect_trends(sql::Database& db, const ReportData& d) {
  std::map<int, nlohmann::json> parameters;
  for (const auto& [c, info] : d.cases) parameters[c] = nlohmann::json::parse(info.parameters);
  std::vector<ReportTrend> out;
  std::set<std::string> stored;
  for (const CaseSummary& c : d.summary.cases)
    for (const ScalarSummary& s : c.scalars) stored.insert(s.name);
  const bool design = d.spec.contains("design");
  for (const std::string& pointer : trend_pointers(parameters)) {
    const nlohmann::json scale =
        design ? d.spec["design"].value("ranges", nlohmann::json::object()).value(pointer, nlohmann::json::object())
               : nlohmann::json::object();
    for (const ScalarQuantity& q : scalar_quantities()) {
      if (!stored.count(q.name)) continue;
      TrendInput in;
      in.over = pointer;
      in.parameters = parameters;
      in.values = load_scalar(db, q.name);
      in.range = q.range;
      in.level = d.options.level;
      in.blocks = d.spec.value("paired", true);
      in.fit_degree = design ? 2 : 0;
      in.log_x = scale.is_object() && scale.value("scale", "") == "log";
      out.push_back({pointer, q.name, compute_trend(in)});
    }
  }
  return out;
}

void add_trend_plots(const ReportData& d, ReportPlots& p) {
  for (std::size_t t = 0; t < d.trends.size(); ++t) {
    const ReportTrend& rt = d.trends[t];
    const ScalarQuantity* q = find_scalar_quantity(rt.scalar);
    double largest = 0.0;
    for (const TrendGroup& g : rt.trend.groups)
      for (const TrendLevel& l : g.levels)
        for (const double v : {l.stats.mean, l.stats.lower, l.stats.upper})
          if (std::isfinite(v)) largest = std::max(largest, std::abs(v));
    const AxisUnit unit = axis_unit(q ? q->unit : "-", largest);
    const double k = unit.scale;
    std::ostringstream data;
    data.precision(12);
    std::vector<std::string> labels;
    for (const TrendGroup& g : rt.trend.groups) {
      if (!labels.empty()) data << "\n\n";
      for (const TrendLevel& l : g.levels) {
        const SampleStats& s = l.stats;
        if (s.n == 0) continue;
        const bool defined = !std::isnan(s.lower);  // n = 1: the point without a bar
        data << l.value.get<double>() << ' ' << s.mean / k << ' ' << (defined ? s.lower : s.mean) / k << ' '
             << (defined ? s.upper : s.mean) / k << '\n';
      }
      labels.push_back(group_label(g.parameters, d.labels));
    }
    const TrendFit& f = rt.trend.fit;
    if (f.defined) {
      data << "\n\n";
      for (const TrendFitPoint& pt : f.points)
        data << pt.x << ' ' << pt.fit / k << ' ' << pt.lower / k << ' ' << pt.upper / k << '\n';
    }
    const std::string name = parameter_name(rt.pointer);
    const std::string xlabel = name + " (" + rt.pointer + ") [" + study_key_unit(rt.pointer) + "]";
    PlotJob j;
    j.anchor = "trend-" + std::to_string(t);
    j.title = rt.scalar + " against " + name;
    j.caption =
        rt.scalar + " [" + unit.unit + "] against " + name + " (" + rt.pointer + ")" +
        (f.defined ? ": per design point the mean of its realisations, and a polynomial of degree " +
                         std::to_string(f.degree) + " with the replicate as a block and its pointwise " +
                         std::to_string(d.level_percent) + " % band (sdem trend --fit)"
                   : ": per case the mean and its " + std::to_string(d.level_percent) +
                         " % t-interval, cases that differ in other parameters as separate lines (sdem trend)") +
        ".";
    j.data = data.str();
    const bool design = f.defined, log_x = f.log_x;
    const std::size_t groups = labels.size();
    j.script = [labels, groups, design, log_x, title = j.title, xlabel, ylabel = rt.scalar + " [" + unit.unit + "]"](
                   const std::string& data, const std::string& out) {
      std::ostringstream g;
      g << "set terminal " << kTrendTerminal << "\nset output " << gnuplot_quote(out)
        << "\nset grid\nset key top left box opaque\nset offsets graph 0.03, graph 0.03, 0, 0\nset xlabel "
        << gnuplot_quote(xlabel) << "\nset ylabel " << gnuplot_quote(ylabel) << "\nset title " << gnuplot_quote(title)
        << "\nset style fill transparent solid 0.2 noborder\n"
        << (log_x ? "set logscale x\n" : "") << "plot ";
      bool first = true;
      if (design) {
        g << gnuplot_quote(data) << " index " << groups << " using 1:3:4 with filledcurves lc 8 notitle, '' index "
          << groups << " using 1:2 with lines lw 2 lc 8 title 'fit'";
        first = false;
      }
      // A design: every point its own group, drawn alike with one legend entry; a sweep: a line per group.
      const bool alike = design && groups > 3;
      for (std::size_t i = 0; i < groups; ++i) {
        g << (first ? "" : ", ") << gnuplot_quote(data) << " index " << i << " using "
          << (design ? "1:2 with points pt 7 ps 0.8" : "1:2:3:4 with yerrorlines lw 2 pt 7") << " lc "
          << (alike ? 1 : i + 1);
        if (alike && i > 0)
          g << " notitle";
        else
          g << " title " << gnuplot_quote(alike ? std::string("design points") : labels[i]);
        first = false;
      }
      g << "\n";
      return g.str();
    };
    p.trend_jobs.push_back(p.jobs.size());
    p.jobs.push_back(std::move(j));
  }
}

void write_trend_section(Page& page, const ReportData& d, const ReportPlots& p) {
  if (d.trends.empty()) return;
  std::ostringstream& h = page.html;
  h << "<section id=\"trends\">\n<h2>Trends over the swept parameters</h2>\n<p>Each scalar against each parameter "
       "the cases vary (<code>sdem trend</code>): per case the mean and its "
    << d.level_percent
    << " % interval, clipped to the quantity's range where it is bounded; for a design, the fitted response with "
       "its band (docs/STATISTICS.md, \"Trends\").</p>\n";
  std::set<std::string> pointers;
  for (const ReportTrend& t : d.trends) pointers.insert(t.pointer);
  for (const std::string& pointer : pointers) {
    h << "<h3>" << html_escape(pointer) << "</h3>\n";
    // The case shares against the parameter (Table 4 with intervals).
    std::map<std::string, const Trend*> share;
    for (const ReportTrend& t : d.trends)
      if (t.pointer == pointer) share[t.scalar] = &t.trend;
    if (share.count(share_scalars().front())) {
      const Trend& first = *share.at(share_scalars().front());
      const bool others = first.groups.size() > 1;
      std::vector<std::string> head = {"case", html_escape(pointer)};
      if (others) head.push_back("other parameters");
      for (const std::string& s : share_scalars())
        if (share.count(s)) head.push_back(html_escape(s));
      h << "<p>The share of the contacts in reach in each case of the law, after preparation and at the end, with "
           "their "
        << d.level_percent << " % intervals.</p>\n";
      page.table_open("trend-shares", head, " data-over=\"" + html_escape(pointer) + "\"");
      // Rows by value of the parameter (a design's points are groups of one), then by group.
      std::vector<std::pair<std::size_t, std::size_t>> rows;
      for (std::size_t g = 0; g < first.groups.size(); ++g)
        for (std::size_t l = 0; l < first.groups[g].levels.size(); ++l) rows.emplace_back(g, l);
      std::stable_sort(rows.begin(), rows.end(), [&](const auto& a, const auto& b) {
        return first.groups[a.first].levels[a.second].value < first.groups[b.first].levels[b.second].value;
      });
      for (const auto& [g, l] : rows) {
        const TrendLevel& lv = first.groups[g].levels[l];
        std::vector<std::string> row = {std::to_string(lv.case_index),
                                        html_escape(format_text("%.6g", lv.value.get<double>()))};
        if (others) row.push_back("<code>" + html_escape(first.groups[g].parameters.dump()) + "</code>");
        for (const std::string& s : share_scalars()) {
          if (!share.count(s)) continue;
          const SampleStats& st = share.at(s)->groups.at(g).levels.at(l).stats;
          std::string cell = number_cell(st.mean) + " ";
          if (std::isnan(st.lower))
            cell += "(n = " + std::to_string(st.n) + ")";
          else if (st.sd == 0.0)
            cell += "(in every realisation)";
          else
            cell += interval_cell(st.lower, st.upper);
          row.push_back(cell);
        }
        page.row(row);
      }
      page.table_close();
    }
    for (std::size_t i = 0; i < d.trends.size(); ++i)
      if (d.trends[i].pointer == pointer) {
        const PlotJob& j = p.jobs[p.trend_jobs[i]];
        h << "<figure class=\"plot trend\" id=\"" << html_escape(j.anchor) << "\" data-trend=\""
          << html_escape(d.trends[i].scalar) << "\">\n"
          << j.svg << "\n<figcaption>" << html_escape(j.caption) << "</figcaption></figure>\n";
      }
  }
  h << "</section>\n";
}

}  // namespace sdem
