#include "ensemble/stats/summary.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/stats/bands.hpp"

#include <algorithm>
#include <map>

namespace sdem {
namespace {

// Where a case's time went: per stage the mean steps and seconds of a realisation, and the share.
void write_costs(const std::vector<StageCost>& costs, std::ostream& out) {
  if (costs.empty()) return;
  double total = 0.0;
  for (const StageCost& c : costs) total += c.mean_seconds;
  out << format_text("  %-32s %4s %13s %13s %13s %6s\n", "stage (time per realisation)", "n", "mean steps", "mean s",
                     "max s", "share");
  for (const StageCost& c : costs)
    out << format_text("  %-32s %4d %13.0f %13.3g %13.3g %5.1f%%\n",
                       format_text("%d %s", c.stage, c.type.c_str()).c_str(), c.n, c.mean_steps, c.mean_seconds,
                       c.max_seconds, total > 0.0 ? 100.0 * c.mean_seconds / total : 0.0);
}

// The variance components of each scalar (docs/STATISTICS.md, "Variance components").
void write_components(const StudySummary& s, const CaseSummary& c, std::ostream& out) {
  if (s.packings == 0 || c.components.empty()) return;
  out << format_text("  variance components, %d packings x %d roughness draws (%g %% intervals):\n", s.packings,
                     s.draws, 100.0 * s.level);
  out << format_text("  %-32s %11s %27s %11s %27s %6s\n", "scalar", "between", "packings", "within", "a packing",
                     "share");
  for (const auto& [name, v] : c.components) {
    if (!v.defined) {
      out << format_text("  %-32s undefined (%d complete packing(s) of %d draw(s))\n", name.c_str(), v.packings,
                         v.draws);
      continue;
    }
    const std::string within = v.within_zero ? std::string("exactly 0: every draw the same")
                                             : format_text("[%11.4g, %11.4g]", v.within_lower, v.within_upper);
    out << format_text("  %-32s %11.4g [%11.4g, %11.4g] %11.4g %27s %5.0f%%%s\n", name.c_str(), v.between,
                       v.between_lower, v.between_upper, v.within, within.c_str(), 100.0 * v.between_share(),
                       v.between_truncated ? " (between: a negative estimate, reported as 0)" : "");
  }
  if (c.components.front().second.dropped > 0)
    out << format_text("  (%d packing(s) left out: a draw failed or is not run)\n",
                       c.components.front().second.dropped);
}

void write_table(const StudySummary& s, std::ostream& out) {
  const std::string level_text = format_text("%g %%", 100.0 * s.level);
  for (const CaseSummary& c : s.cases) {
    out << "case " << c.case_index << " " << c.info.parameters << ": " << describe_counts(c.info) << '\n';
    if (!c.info.absent.empty()) out << "  absent: " << describe_absent(c.info, s.scope.shards, 50) << '\n';
    if (c.stopping) out << "  stopping: " << describe(*c.stopping) << '\n';
    for (const FailedRealisation& f : c.failures)
      out << "  failed: replicate " << f.replicate << ": " << f.error << '\n';
    out << format_text("  %-32s %4s %13s %13s %27s\n", "scalar", "n", "mean", "sd",
                       (level_text + " CI of the mean").c_str());
    for (const ScalarSummary& v : c.scalars) {
      const SampleStats& st = v.stats;
      std::string interval =
          st.n < 2 ? std::string("undefined (n = 1)") : format_text("[%12.6g, %12.6g]", st.lower, st.upper);
      if (st.n >= 2 && st.sd == 0.0) interval += format_text(" (%g in every realisation)", st.mean);
      if (st.clipped) interval += " (clipped to its range)";
      out << format_text("  %-32s %4zu %13.6g %13s   %s\n", v.name.c_str(), st.n, st.mean,
                         st.n < 2 ? "-" : format_text("%.6g", st.sd).c_str(), interval.c_str());
    }
    write_costs(c.costs, out);
    write_components(s, c, out);
  }
  if (s.runs.empty()) {
    out << "runs: none recorded (a database written before sdem kept its runs table)\n";
    return;
  }
  out << "runs (the runs table):\n";
  for (const RunRecord& r : s.runs) {
    out << "  " << r.kind << ' ' << r.started << " to " << (r.ended.empty() ? std::string("?") : r.ended) << ", "
        << describe_exit(r) << ", " << r.threads << " thread(s)" << (r.shard.empty() ? "" : ", shard " + r.shard)
        << ", " << r.host << " (" << r.cpu << ", " << r.cores << " cores)"
        << (r.source.empty() ? "" : ", copied from " + r.source) << '\n';
    out << "    " << r.sdem_version << "\n    " << r.command << '\n';
  }
}

void write_csv(const StudySummary& s, std::ostream& out) {
  out << "case,parameters,done,failed,asked,not_run,scalar,n,mean,sd,lower,upper,clipped\n";
  for (const CaseSummary& c : s.cases)
    for (const ScalarSummary& v : c.scalars)
      out << c.case_index << ',' << csv_field(c.info.parameters) << ',' << c.info.done << ',' << c.info.failed << ','
          << (c.info.asked >= 0 ? std::to_string(c.info.asked) : std::string()) << ',' << c.info.not_run() << ','
          << csv_field(v.name) << ',' << v.stats.n << ',' << csv_number(v.stats.mean) << ',' << csv_number(v.stats.sd)
          << ',' << csv_number(v.stats.lower) << ',' << csv_number(v.stats.upper) << ',' << (v.stats.clipped ? 1 : 0)
          << '\n';
}

// The t-interval of the mean, clipped to the scalar's range where it is bounded by definition.
SampleStats bounded_stats(const std::string& name, const std::vector<double>& values, double level) {
  SampleStats st = sample_stats(values, level);
  if (const ScalarQuantity* q = find_scalar_quantity(name)) st.clipped = clip_to_range(st.lower, st.upper, q->range);
  return st;
}

}  // namespace

StudySummary summarise(const std::map<int, CaseInfo>& cases, const ScalarValues& scalars,
                       const std::vector<FailedRealisation>& failed, const std::map<int, StoppingState>& stopping,
                       std::vector<RunRecord> runs, double level, const std::vector<StageCost>& costs) {
  check_level(level);
  StudySummary out;
  out.level = level;
  std::vector<std::string> order;  // names as they first appear, by case then name
  for (const auto& [c, by_name] : scalars)
    for (const auto& [name, values] : by_name)
      if (std::find(order.begin(), order.end(), name) == order.end()) order.push_back(name);
  std::map<int, std::vector<FailedRealisation>> failures;
  for (const FailedRealisation& f : failed) failures[f.case_index].push_back(f);
  for (const auto& [c, info] : cases) {
    CaseSummary cs;
    cs.case_index = c;
    cs.info = info;
    cs.failures = failures[c];
    if (const auto st = stopping.find(c); st != stopping.end()) cs.stopping = st->second;
    if (const auto it = scalars.find(c); it != scalars.end())
      for (const std::string& name : order)
        if (const auto v = it->second.find(name); v != it->second.end())
          cs.scalars.push_back({name, bounded_stats(name, v->second, level)});
    for (const StageCost& k : costs)
      if (k.case_index == c) cs.costs.push_back(k);
    out.cases.push_back(std::move(cs));
  }
  out.runs = std::move(runs);
  return out;
}

std::vector<std::string> summary_warnings(const StudySummary& s) {
  std::vector<std::string> out;
  std::map<int, CaseInfo> cases;
  for (const CaseSummary& c : s.cases) cases[c.case_index] = c.info;
  for (const std::string& w : completeness_warnings(cases, s.scope)) out.push_back(std::string("sdem: warning: ") + w);
  for (const CaseSummary& c : s.cases) {
    if (c.info.failed > 0)
      out.push_back(
          format_text("sdem: warning: case %d: %d realisation(s) failed; intervals are over the %d done "
                      "ones, and failures can bias them",
                      c.case_index, c.info.failed, c.info.done));
    if (c.info.done == 1)
      out.push_back(format_text("sdem: warning: case %d: one realisation: intervals are undefined", c.case_index));
  }
  return out;
}

nlohmann::json summary_json(const StudySummary& s) {
  nlohmann::json doc = nlohmann::json::array();
  for (const CaseSummary& c : s.cases) {
    nlohmann::json jc = {{"case", c.case_index},
                         {"parameters", nlohmann::json::parse(c.info.parameters)},
                         {"done", c.info.done},
                         {"failed", c.info.failed},
                         {"asked", c.info.asked >= 0 ? nlohmann::json(c.info.asked) : nlohmann::json()},
                         {"asked_max", c.info.asked_max >= 0 ? nlohmann::json(c.info.asked_max) : nlohmann::json()},
                         {"not_run", c.info.not_run()},
                         {"absent", c.info.absent},
                         {"shard", s.scope.shard >= 0 ? nlohmann::json(std::to_string(s.scope.shard) + "/" +
                                                                       std::to_string(s.scope.shards))
                                                      : nlohmann::json()},
                         {"scalars", nlohmann::json::object()}};
    nlohmann::json jf = nlohmann::json::array();
    for (const FailedRealisation& f : c.failures) jf.push_back({{"replicate", f.replicate}, {"error", f.error}});
    jc["failures"] = jf;
    if (c.stopping) jc["stopping"] = to_json(*c.stopping);
    nlohmann::json js = nlohmann::json::array();
    for (const StageCost& k : c.costs)
      js.push_back({{"stage", k.stage},
                    {"type", k.type},
                    {"n", k.n},
                    {"mean_steps", k.mean_steps},
                    {"mean_seconds", k.mean_seconds},
                    {"max_seconds", k.max_seconds},
                    {"total_seconds", k.total_seconds}});
    jc["stages"] = js;
    if (s.packings > 0) {
      nlohmann::json comp = nlohmann::json::object(), curves = nlohmann::json::object();
      for (const auto& [name, vc] : c.components) comp[name] = components_json(vc);
      for (const auto& [q, points] : c.curve_components)
        for (const auto& [stage, x, vc] : points) {
          nlohmann::json p = components_json(vc);
          p["stage"] = stage;
          p["x"] = x;
          curves[q].push_back(p);
        }
      jc["components"] = comp;
      jc["curve_components"] = curves;
    }
    for (const ScalarSummary& v : c.scalars)
      jc["scalars"][v.name] = {{"n", v.stats.n},
                               {"mean", json_number(v.stats.mean)},
                               {"sd", json_number(v.stats.sd)},
                               {"lower", json_number(v.stats.lower)},
                               {"upper", json_number(v.stats.upper)},
                               {"clipped", v.stats.clipped},
                               {"constant", v.stats.n >= 2 && v.stats.sd == 0.0}};
    doc.push_back(jc);
  }
  return doc;
}

void write_summary(const StudySummary& s, const std::string& format, std::ostream& out, std::ostream& warnings) {
  if (format != "table" && format != "csv" && format != "json")
    throw InputError("--format: must be table, csv or json (got " + format + ")");
  for (const std::string& w : summary_warnings(s)) warnings << w << '\n';
  if (format == "json")
    out << summary_json(s).dump(2) << '\n';
  else if (format == "csv")
    write_csv(s, out);
  else
    write_table(s, out);
}

}  // namespace sdem
