#include "ensemble/stats/summary.hpp"

#include "engine/core/error.hpp"
#include "ensemble/stats/stats.hpp"
#include "ensemble/store/store.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <map>
#include <vector>

namespace sdem {

void write_summary(const std::string& db_path, const std::string& format, std::ostream& out, double level) {
  if (format != "table" && format != "csv" && format != "json")
    throw InputError("--format: must be table, csv or json (got " + format + ")");
  auto db = open_results(db_path);
  std::map<int, std::string> parameters;
  {
    sql::Statement q(*db, "SELECT case_index, parameters FROM cases ORDER BY case_index");
    while (q.step()) parameters[static_cast<int>(q.column_int(0))] = q.column_text(1);
  }
  std::map<int, std::pair<int, int>> counts;  // done, failed
  {
    sql::Statement q(*db, "SELECT case_index, status, COUNT(*) FROM realisations GROUP BY case_index, status");
    while (q.step()) {
      auto& c = counts[static_cast<int>(q.column_int(0))];
      (q.column_text(1) == "done" ? c.first : c.second) = static_cast<int>(q.column_int(2));
    }
  }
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
  nlohmann::json doc = nlohmann::json::array();
  if (format == "csv") out << "case,parameters,done,failed,scalar,n,mean,sd,lower,upper\n";
  char line[512];
  for (const auto& [c, params] : parameters) {
    const auto [done, failed] = counts[c];
    nlohmann::json jc = {{"case", c}, {"parameters", nlohmann::json::parse(params)}, {"done", done},
                         {"failed", failed}, {"scalars", nlohmann::json::object()}};
    if (format == "table") {
      out << "case " << c << " " << params << ": " << done << " done, " << failed << " failed\n";
      std::snprintf(line, sizeof line, "  %-32s %4s %13s %13s %27s\n", "scalar", "n", "mean", "sd",
                    "95 % CI of the mean");
      out << line;
    }
    for (const std::string& name : order) {
      const auto it = values[c].find(name);
      if (it == values[c].end()) continue;
      const SampleStats s = sample_stats(it->second, level);
      jc["scalars"][name] = {{"n", s.n}, {"mean", s.mean}, {"sd", s.sd}, {"lower", s.lower}, {"upper", s.upper}};
      if (format == "table") {
        std::snprintf(line, sizeof line, "  %-32s %4zu %13.6g %13.6g   [%12.6g, %12.6g]\n", name.c_str(), s.n, s.mean,
                      s.sd, s.lower, s.upper);
        out << line;
      } else if (format == "csv") {
        std::snprintf(line, sizeof line, "%d,\"%s\",%d,%d,%s,%zu,%.10g,%.10g,%.10g,%.10g\n", c, params.c_str(), done,
                      failed, name.c_str(), s.n, s.mean, s.sd, s.lower, s.upper);
        // CSV: double the quotes inside the parameters field
        std::string l(line);
        std::string fixed;
        const auto p0 = l.find(",\"") + 2, p1 = l.rfind("\",");
        fixed = l.substr(0, p0);
        for (std::size_t i = p0; i < p1; ++i) fixed += l[i] == '"' ? std::string("\"\"") : std::string(1, l[i]);
        fixed += l.substr(p1);
        out << fixed;
      }
    }
    doc.push_back(jc);
  }
  if (format == "json") out << doc.dump(2) << '\n';
}

}  // namespace sdem
