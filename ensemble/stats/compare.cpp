#include "ensemble/stats/compare.hpp"

#include "engine/core/error.hpp"
#include "ensemble/stats/stats.hpp"
#include "ensemble/store/store.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <vector>

namespace sdem {

void write_comparison(const std::string& db_path, const std::string& quantity, int case_a, int case_b, double level,
                      std::ostream& out) {
  auto db = open_results(db_path);
  const auto& names = record_quantities();
  const bool curve = std::find(names.begin(), names.end(), quantity) != names.end();
  std::map<double, std::map<int, std::map<int, double>>> v;  // x -> case -> replicate -> value
  if (curve) {
    sql::Statement q(*db, "SELECT r.x, r.case_index, r.replicate, r.value FROM records r JOIN realisations s "
                          "ON s.case_index = r.case_index AND s.replicate = r.replicate AND s.status = 'done' "
                          "WHERE r.quantity = ? AND r.case_index IN (?, ?)");
    q.bind(1, quantity).bind(2, case_a).bind(3, case_b);
    while (q.step()) v[q.column_double(0)][static_cast<int>(q.column_int(1))][static_cast<int>(q.column_int(2))] = q.column_double(3);
  } else {
    sql::Statement q(*db, "SELECT case_index, replicate, value FROM scalars WHERE name = ? AND case_index IN (?, ?)");
    q.bind(1, quantity).bind(2, case_a).bind(3, case_b);
    while (q.step()) v[0.0][static_cast<int>(q.column_int(0))][static_cast<int>(q.column_int(1))] = q.column_double(2);
    if (v.empty())
      throw InputError("--quantity: '" + quantity + "' is neither a recorded quantity nor a scalar of this database "
                       "(docs/DATABASE.md lists them)");
  }
  if (v.empty()) throw InputError("--case: no results for cases " + std::to_string(case_a) + " and " + std::to_string(case_b));
  out << (curve ? "x," : "") << "n,mean_difference,sd,lower,upper\n";
  char line[256];
  for (const auto& [x, cases] : v) {
    const auto a = cases.find(case_a), b = cases.find(case_b);
    std::vector<double> d;
    if (a != cases.end() && b != cases.end())
      for (const auto& [r, value] : b->second) {
        const auto it = a->second.find(r);
        if (it != a->second.end()) d.push_back(value - it->second);
      }
    const SampleStats s = sample_stats(d, level);
    if (curve) std::snprintf(line, sizeof line, "%.10g,%zu,%.10g,%.10g,%.10g,%.10g\n", x, s.n, s.mean, s.sd, s.lower, s.upper);
    else std::snprintf(line, sizeof line, "%zu,%.10g,%.10g,%.10g,%.10g\n", s.n, s.mean, s.sd, s.lower, s.upper);
    out << line;
  }
}

}  // namespace sdem
