#include "ensemble/stats/summary.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/stats/bands.hpp"
#include "ensemble/stats/stats.hpp"
#include "ensemble/stats/stopping.hpp"
#include "ensemble/store/store.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <vector>

namespace sdem {

void write_summary(const std::string& db_path, const std::string& format, std::ostream& out, std::ostream& warnings,
                   double level) {
  if (format != "table" && format != "csv" && format != "json")
    throw InputError("--format: must be table, csv or json (got " + format + ")");
  check_level(level);
  auto db = open_results(db_path);
  const auto cases = case_info(*db);
  std::map<int, std::map<std::string, std::vector<double>>> values;
  std::vector<std::string> order;
  {
    sql::Statement q(*db, "SELECT case_index, name, value FROM scalars ORDER BY case_index, name, replicate");
    while (q.step()) {
      const std::string name = q.column_text(1);
      values[static_cast<int>(q.column_int(0))][name].push_back(q.column_double(2));
      if (std::find(order.begin(), order.end(), name) == order.end()) order.push_back(name);
    }
  }
  std::map<int, std::vector<std::pair<int, std::string>>> failures;  // case -> (replicate, reason)
  {
    sql::Statement q(*db,
                     "SELECT case_index, replicate, error FROM realisations WHERE status = 'failed' "
                     "ORDER BY case_index, replicate");
    while (q.step())
      failures[static_cast<int>(q.column_int(0))].emplace_back(static_cast<int>(q.column_int(1)), q.column_text(2));
  }
  const std::map<int, StoppingState> stopping = stopping_states(*db);
  nlohmann::json doc = nlohmann::json::array();
  if (format == "csv") out << "case,parameters,done,failed,scalar,n,mean,sd,lower,upper\n";
  const std::string level_text = format_text("%g %%", 100.0 * level);
  for (const auto& [c, info] : cases) {
    if (info.failed > 0)
      warnings << "sdem: warning: case " << c << ": " << info.failed
               << " realisation(s) failed; intervals are over the " << info.done
               << " done ones, and failures can bias them\n";
    if (info.done == 1) warnings << "sdem: warning: case " << c << ": one realisation: intervals are undefined\n";
    nlohmann::json jc = {{"case", c},
                         {"parameters", nlohmann::json::parse(info.parameters)},
                         {"done", info.done},
                         {"failed", info.failed},
                         {"scalars", nlohmann::json::object()}};
    nlohmann::json jf = nlohmann::json::array();
    for (const auto& [r, why] : failures[c]) jf.push_back({{"replicate", r}, {"error", why}});
    jc["failures"] = jf;
    const auto st = stopping.find(c);
    if (st != stopping.end()) jc["stopping"] = to_json(st->second);
    if (format == "table") {
      out << "case " << c << " " << info.parameters << ": " << info.done << " done, " << info.failed << " failed\n";
      if (st != stopping.end()) out << "  stopping: " << describe(st->second) << '\n';
      for (const auto& [r, why] : failures[c]) out << "  failed: replicate " << r << ": " << why << '\n';
      out << format_text("  %-32s %4s %13s %13s %27s\n", "scalar", "n", "mean", "sd",
                         (level_text + " CI of the mean").c_str());
    }
    for (const std::string& name : order) {
      const auto it = values[c].find(name);
      if (it == values[c].end()) continue;
      const SampleStats s = sample_stats(it->second, level);
      jc["scalars"][name] = {{"n", s.n},
                             {"mean", json_number(s.mean)},
                             {"sd", json_number(s.sd)},
                             {"lower", json_number(s.lower)},
                             {"upper", json_number(s.upper)}};
      if (format == "table") {
        const std::string interval =
            s.n < 2 ? std::string("undefined (n = 1)") : format_text("[%12.6g, %12.6g]", s.lower, s.upper);
        out << format_text("  %-32s %4zu %13.6g %13s   %s\n", name.c_str(), s.n, s.mean,
                           s.n < 2 ? "-" : format_text("%.6g", s.sd).c_str(), interval.c_str());
      } else if (format == "csv") {
        out << c << ',' << csv_field(info.parameters) << ',' << info.done << ',' << info.failed << ','
            << csv_field(name) << ',' << s.n << ',' << csv_number(s.mean) << ',' << csv_number(s.sd) << ','
            << csv_number(s.lower) << ',' << csv_number(s.upper) << '\n';
      }
    }
    doc.push_back(jc);
  }
  if (format == "json") out << doc.dump(2) << '\n';
  if (format != "table") return;
  const std::vector<RunRecord> runs = read_runs(*db);
  if (runs.empty()) {
    out << "runs: none recorded (a database written before sdem kept its runs table)\n";
    return;
  }
  out << "runs (the runs table):\n";
  for (const RunRecord& r : runs) {
    out << "  " << r.kind << ' ' << r.started << " to " << (r.ended.empty() ? std::string("?") : r.ended) << ", "
        << describe_exit(r) << ", " << r.threads << " thread(s)" << (r.shard.empty() ? "" : ", shard " + r.shard)
        << ", " << r.host << " (" << r.cpu << ", " << r.cores << " cores)"
        << (r.source.empty() ? "" : ", copied from " + r.source) << '\n';
    out << "    " << r.sdem_version << "\n    " << r.command << '\n';
  }
}

}  // namespace sdem
