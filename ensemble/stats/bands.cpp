#include "ensemble/stats/bands.hpp"

#include "engine/core/error.hpp"
#include "ensemble/run/random_stream.hpp"
#include "ensemble/stats/stats.hpp"
#include "ensemble/store/store.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace sdem {

std::string quantity_unit(const std::string& q) {
  if (q.find("stress") != std::string::npos) return "Pa";
  if (q.find("force") != std::string::npos) return "N";
  if (q == "kinetic_energy") return "J";
  return "-";
}

std::vector<std::string> case_labels(const std::string& db_path) {
  auto db = open_results(db_path);
  sql::Statement q(*db, "SELECT case_index, parameters FROM cases ORDER BY case_index");
  std::vector<std::string> out;
  while (q.step()) out.push_back(q.column_text(1));
  return out;
}

std::vector<BandPoint> compute_bands(const std::string& db_path, const std::string& quantity, double level,
                                     BandKind kind, int bootstrap, std::uint64_t seed) {
  const auto& names = record_quantities();
  if (std::find(names.begin(), names.end(), quantity) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError("--quantity: unknown quantity '" + quantity + "'; use one of " + list);
  }
  if (!(level > 0.0 && level < 1.0)) throw InputError("--level: must be in (0, 1)");
  auto db = open_results(db_path);
  // Curves of the loading stage (with the end of the isotropic stage at x = 0), per case and
  // replicate, only from realisations that are done.
  sql::Statement q(*db,
                   "SELECT r.case_index, r.replicate, r.x, r.value FROM records r JOIN realisations s "
                   "ON s.case_index = r.case_index AND s.replicate = r.replicate AND s.status = 'done' "
                   "WHERE r.quantity = ? ORDER BY r.case_index, r.x, r.replicate");
  q.bind(1, quantity);
  std::map<int, std::map<double, std::map<int, double>>> data;  // case -> x -> replicate -> value
  while (q.step())
    data[static_cast<int>(q.column_int(0))][q.column_double(2)][static_cast<int>(q.column_int(1))] = q.column_double(3);
  std::vector<BandPoint> out;
  for (const auto& [c, curve] : data) {
    std::vector<BandPoint> pts;
    for (const auto& [x, reps] : curve) {
      std::vector<double> v;
      for (const auto& [r, value] : reps) v.push_back(value);
      const SampleStats s = sample_stats(v, level);
      BandPoint p{c, x, s.n, s.mean, s.sd, s.lower, s.upper};
      if (kind == BandKind::prediction && s.n > 1) {
        const double half = student_t_quantile(level, s.n - 1.0) * s.sd * std::sqrt(1.0 + 1.0 / s.n);
        p.lower = s.mean - half;
        p.upper = s.mean + half;
      }
      pts.push_back(p);
    }
    if (kind == BandKind::simultaneous) {
      // Max-t bootstrap: resample replicates (whole curves), M_b = max_x |mean*_x - mean_x| / se*_x;
      // the band is mean_x +- quantile_level(M) se_x.
      std::vector<int> replicates;
      for (const auto& [x, reps] : curve)
        for (const auto& [r, v] : reps)
          if (std::find(replicates.begin(), replicates.end(), r) == replicates.end()) replicates.push_back(r);
      const std::size_t n = replicates.size();
      if (n >= 2) {
        RandomStream rs(seed, static_cast<std::uint32_t>(c), 0, StreamId::other);
        std::vector<double> maxima;
        for (int b = 0; b < bootstrap; ++b) {
          std::vector<int> pick(n);
          for (auto& p : pick) p = replicates[std::min<std::size_t>(n - 1, static_cast<std::size_t>(rs.uniform() * n))];
          double m = 0.0;
          std::size_t i = 0;
          for (const auto& [x, reps] : curve) {
            std::vector<double> v;
            for (int p : pick) {
              const auto it = reps.find(p);
              if (it != reps.end()) v.push_back(it->second);
            }
            const SampleStats s = sample_stats(v, level);
            if (s.n > 1 && s.sd > 0.0) m = std::max(m, std::abs(s.mean - pts[i].mean) / (s.sd / std::sqrt(double(s.n))));
            ++i;
          }
          maxima.push_back(m);
        }
        std::sort(maxima.begin(), maxima.end());
        const double crit = maxima[std::min<std::size_t>(maxima.size() - 1, static_cast<std::size_t>(level * maxima.size()))];
        for (BandPoint& p : pts) {
          const double se = p.n > 0 ? p.sd / std::sqrt(double(p.n)) : 0.0;
          p.lower = p.mean - crit * se;
          p.upper = p.mean + crit * se;
        }
      }
    }
    out.insert(out.end(), pts.begin(), pts.end());
  }
  return out;
}

void write_bands(const std::vector<BandPoint>& bands, const std::string& format, std::ostream& out) {
  if (format == "csv") {
    out << "case,x,n,mean,sd,lower,upper\n";
    char line[256];
    for (const BandPoint& p : bands) {
      std::snprintf(line, sizeof line, "%d,%.10g,%zu,%.10g,%.10g,%.10g,%.10g\n", p.case_index, p.x, p.n, p.mean, p.sd,
                    p.lower, p.upper);
      out << line;
    }
  } else if (format == "json") {
    nlohmann::json doc = nlohmann::json::array();
    for (const BandPoint& p : bands)
      doc.push_back({{"case", p.case_index}, {"x", p.x}, {"n", p.n}, {"mean", p.mean}, {"sd", p.sd},
                     {"lower", p.lower}, {"upper", p.upper}});
    out << doc.dump(2) << '\n';
  } else {
    throw InputError("--format: must be csv or json (got " + format + ")");
  }
}

}  // namespace sdem
