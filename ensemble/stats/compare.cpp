#include "ensemble/stats/compare.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/stats/bands.hpp"
#include "ensemble/stats/stats.hpp"
#include "ensemble/store/queries.hpp"

#include <algorithm>
#include <map>
#include <tuple>
#include <vector>

namespace sdem {

PairedComparison paired_differences(const PairedValues& values, int case_a, int case_b, double level, bool curve) {
  check_level(level);
  PairedComparison result;
  result.curve = curve;
  for (const auto& [key, by_case] : values) {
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

void write_comparison(const PairedComparison& p, std::ostream& out) {
  out << (p.curve ? "stage,x," : "") << "n,mean_difference,sd,lower,upper\n";
  for (const PairedDifference& d : p.points) {
    const SampleStats& s = d.stats;
    if (p.curve) out << d.stage << ',' << csv_number(d.x) << ',';
    out << s.n << ',' << csv_number(s.mean) << ',' << csv_number(s.sd) << ',' << csv_number(s.lower) << ','
        << csv_number(s.upper) << '\n';
  }
}

}  // namespace sdem
