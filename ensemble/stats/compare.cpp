#include "ensemble/stats/compare.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/stats/bands.hpp"
#include "ensemble/stats/stats.hpp"
#include "ensemble/store/store.hpp"

#include <algorithm>
#include <map>
#include <tuple>
#include <vector>

namespace sdem {

PairedComparison paired_differences(sql::Database& db, const std::string& quantity, int case_a, int case_b,
                                    double level) {
  check_level(level);
  const bool curve = find_record_quantity(quantity) != nullptr;
  // (stage, x) -> case -> replicate -> value
  std::map<std::pair<int, double>, std::map<int, std::map<int, double>>> v;
  if (curve) {
    for (int c : {case_a, case_b})
      for (const CurveBlock& b : load_curves(db, quantity, c))
        for (std::size_t j = 0; j < b.x.size(); ++j)
          for (const auto& [r, value] : b.values[j]) v[{b.stage, b.x[j]}][c][r] = value;
  } else {
    const auto by_case = load_scalar(db, quantity);
    if (by_case.empty())
      throw InputError("--quantity: '" + quantity +
                       "' is neither a recorded quantity nor a scalar of this database "
                       "(docs/DATABASE.md lists them)");
    for (int c : {case_a, case_b})
      if (const auto it = by_case.find(c); it != by_case.end()) v[{0, 0.0}][c] = it->second;
  }
  PairedComparison result;
  result.curve = curve;
  for (const auto& [key, by_case] : v) {
    const auto a = by_case.find(case_a), b = by_case.find(case_b);
    std::vector<double> d;
    if (a != by_case.end() && b != by_case.end())
      for (const auto& [r, value] : b->second) {
        const auto it = a->second.find(r);
        if (it != a->second.end()) d.push_back(value - it->second);
      }
    result.points.push_back({key.first, key.second, sample_stats(d, level)});
  }
  return result;
}

void write_comparison(const std::string& db_path, const std::string& quantity, int case_a, int case_b, double level,
                      std::ostream& out) {
  check_level(level);
  auto db = open_results(db_path);
  const auto cases = case_info(*db);
  for (int c : {case_a, case_b})
    if (!cases.count(c))
      throw InputError("--case: no case " + std::to_string(c) + " in " + db_path + " (its cases are 0 to " +
                       std::to_string(cases.empty() ? -1 : cases.rbegin()->first) + ")");
  const PairedComparison p = paired_differences(*db, quantity, case_a, case_b, level);
  out << (p.curve ? "stage,x," : "") << "n,mean_difference,sd,lower,upper\n";
  for (const PairedDifference& d : p.points) {
    const SampleStats& s = d.stats;
    if (p.curve) out << d.stage << ',' << csv_number(d.x) << ',';
    out << s.n << ',' << csv_number(s.mean) << ',' << csv_number(s.sd) << ',' << csv_number(s.lower) << ','
        << csv_number(s.upper) << '\n';
  }
}

}  // namespace sdem
