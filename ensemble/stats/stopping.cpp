#include "ensemble/stats/stopping.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/stats/bands.hpp"
#include "ensemble/stats/simultaneous.hpp"
#include "ensemble/stats/stats.hpp"
#include "ensemble/store/queries.hpp"
#include "ensemble/study/reader.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sdem {
std::vector<CurveBlock> criterion_blocks(std::vector<CurveBlock> all) {
  std::vector<CurveBlock> loading;
  for (const CurveBlock& b : all)
    if (b.stage >= 1) loading.push_back(b);
  return loading.empty() ? all : loading;
}

StoppingState evaluate_stopping(const StoppingRule& rule, int minimum, int case_index, const CaseInfo& counts,
                                const std::vector<CurveBlock>& blocks, const std::vector<double>& scalar) {
  StoppingState s;
  s.case_index = case_index;
  s.done = counts.done;
  s.failed = counts.failed;
  const BandKind kind = parse_band_kind(rule.kind, "/stopping/kind");
  double scale = 0.0;
  s.half_width = kUndefined;
  if (find_record_quantity(rule.quantity)) {
    double widest = -1.0;
    for (const CurveBlock& c : blocks) {
      const BandBlock b = band_of(c, kind, rule.level);
      scale = std::max(scale, b.max_abs_mean());
      for (const BandPoint& p : b.points) {
        const double h = std::isnan(p.lower) ? std::numeric_limits<double>::infinity() : 0.5 * (p.upper - p.lower);
        if (h > widest) {
          widest = h;
          s.stage = b.stage;
          s.x = p.x;
        }
      }
    }
    if (widest >= 0.0 && std::isfinite(widest)) s.half_width = widest;
  } else {
    const SampleStats st = sample_stats(scalar, rule.level);
    scale = std::abs(st.mean);
    s.half_width = st.n >= 2 ? st.half_width() : kUndefined;
  }
  s.target = rule.half_width > 0.0 ? rule.half_width : rule.relative_half_width * scale;
  s.met = s.done >= minimum && !std::isnan(s.half_width) && s.half_width <= s.target;
  s.exhausted = !s.met && s.done + s.failed >= rule.max_realisations;
  return s;
}

std::string describe(const StoppingState& s) {
  std::string where = s.stage >= 0 ? format_text(" (widest at stage %d, x %g)", s.stage, s.x) : std::string();
  const std::string width = std::isnan(s.half_width) ? std::string("undefined") : format_text("%.4g", s.half_width);
  const char* verdict = s.met ? "target met" : s.exhausted ? "max_realisations reached, target NOT met" : "running";
  return format_text("n = %d (%d failed), half-width %s, target %.4g: %s%s", s.done, s.failed, width.c_str(), s.target,
                     verdict, where.c_str());
}

nlohmann::json to_json(const StoppingState& s) {
  return {{"done", s.done},
          {"failed", s.failed},
          {"half_width", json_number(s.half_width)},
          {"target", s.target},
          {"met", s.met},
          {"exhausted", s.exhausted},
          {"stage", s.stage >= 0 ? nlohmann::json(s.stage) : nlohmann::json()},
          {"x", s.stage >= 0 ? nlohmann::json(s.x) : nlohmann::json()}};
}

namespace {

constexpr int kMaxPlanned = 100'000'000;

// Smallest N >= 2 with c(N) sd / sqrt(N) <= target; c(N) non-increasing, so the half-width
// decreases in N: doubling, then bisection. kMaxPlanned + 1 when not reachable.
template <class Critical>
int needed(double sd, double target, const Critical& critical) {
  if (!(sd > 0.0)) return 2;
  if (!(target > 0.0)) return kMaxPlanned + 1;
  const auto ok = [&](int n) { return critical(n) * sd / std::sqrt(static_cast<double>(n)) <= target; };
  int lo = 1, hi = 2;
  while (!ok(hi)) {
    if (hi >= kMaxPlanned) return kMaxPlanned + 1;
    lo = hi;
    hi = std::min(2 * hi, kMaxPlanned);
  }
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    (ok(mid) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

void check_plan_options(const PlanOptions& o) {
  if (o.format != "table" && o.format != "json")
    throw InputError("--format: must be table or json (got " + o.format + ")");
  if ((o.half_width > 0.0) == (o.relative_half_width > 0.0))
    throw InputError("--half-width / --relative-half-width: give exactly one, > 0");
  if (o.relative_half_width >= 1.0) throw InputError("--relative-half-width: must be in (0, 1)");
  check_level(o.level);
  if (const BandKind k = parse_band_kind(o.kind); k == BandKind::prediction || k == BandKind::conformal)
    throw InputError("--kind: must be mean or simultaneous (a band for a new specimen has no half-width to plan)");
  if (!find_record_quantity(o.quantity) && !find_scalar_quantity(o.quantity))
    throw InputError("--quantity: '" + o.quantity + "' is neither a recorded quantity nor a scalar (docs/DATABASE.md)");
}

nlohmann::json plan_row(const PlanOptions& o, int c, const CaseInfo& info, double seconds,
                        const std::vector<CurveBlock>& blocks, const std::vector<double>& scalar) {
  const BandKind kind = parse_band_kind(o.kind);
  const bool curve = find_record_quantity(o.quantity) != nullptr;
  nlohmann::json row = {{"case", c}, {"stage", nullptr}, {"x", nullptr}, {"n", info.done}};
  double sd = kUndefined, critical = kUndefined;
  int n_needed = -1;
  if (curve) {
    double scale = 0.0;
    for (const CurveBlock& b : blocks) scale = std::max(scale, band_of(b, BandKind::mean, o.level).max_abs_mean());
    const double target = o.half_width > 0.0 ? o.half_width : o.relative_half_width * scale;
    for (const CurveBlock& b : blocks) {
      const BandBlock band = band_of(b, kind, o.level);
      // The process length of the stage from the pilot (not estimable below 3 replicates:
      // then Bonferroni) and the number of points with a spread.
      double length = std::numeric_limits<double>::infinity();
      int m = 0;
      if (kind == BandKind::simultaneous) {
        std::vector<int> cols;
        Eigen::MatrixXd y;
        const std::size_t n = b.values.empty() ? 0 : b.values[0].size();
        bool rectangular = n >= 3;
        for (const auto& v : b.values) rectangular = rectangular && v.size() == n;
        if (rectangular) {
          std::vector<double> col(n);
          for (std::size_t j = 0; j < b.values.size(); ++j) {
            for (std::size_t i = 0; i < n; ++i) col[i] = b.values[j][i].second;
            if (!zero_spread(col.data(), n)) cols.push_back(static_cast<int>(j));
          }
          y.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(cols.size()));
          for (std::size_t k = 0; k < cols.size(); ++k)
            for (std::size_t i = 0; i < n; ++i) y(i, k) = b.values[cols[k]][i].second;
          m = static_cast<int>(cols.size());
          if (m > 0) length = residual_length(y);
        } else {
          m = static_cast<int>(b.values.size());
        }
      }
      const auto crit = [&](int n) {
        return kind == BandKind::mean ? student_t_quantile(o.level, n - 1.0)
                                      : simultaneous_critical_value(n, std::max(m, 1), length, o.level).value;
      };
      for (const BandPoint& p : band.points) {
        if (p.n < 2) continue;
        const int need = needed(p.sd, target, crit);
        if (need > n_needed) {
          n_needed = need;
          sd = p.sd;
          critical = band.critical_value;
          row["stage"] = b.stage;
          row["x"] = p.x;
        }
      }
    }
  } else {
    const SampleStats s = sample_stats(scalar, o.level);
    if (s.n >= 2) {
      sd = s.sd;
      critical = student_t_quantile(o.level, s.n - 1.0);
      const double target = o.half_width > 0.0 ? o.half_width : o.relative_half_width * std::abs(s.mean);
      n_needed = needed(s.sd, target, [&](int n) { return student_t_quantile(o.level, n - 1.0); });
    }
  }
  row["sd"] = json_number(sd);
  row["critical_value"] = json_number(critical);
  const bool known = n_needed >= 2 && n_needed <= kMaxPlanned;
  row["n_needed"] = known ? nlohmann::json(n_needed) : nlohmann::json();
  row["cpu_seconds"] = known ? json_number(std::max(0, n_needed - info.done) * seconds) : nlohmann::json();
  return row;
}

void write_plan_rows(const PlanOptions& o, const nlohmann::json& rows, std::ostream& out) {
  if (o.format == "json") {
    out << rows.dump(2) << '\n';
    return;
  }
  out << format_text("%5s %6s %10s %6s %13s %9s %10s %12s\n", "case", "stage", "x", "n", "sd", "c", "n_needed",
                     "cpu_seconds");
  const auto cell = [](const nlohmann::json& v, const char* fmt) {
    if (v.is_null()) return std::string("-");
    return v.is_number_integer() ? format_text(fmt, static_cast<double>(v.get<long long>()))
                                 : format_text(fmt, v.get<double>());
  };
  for (const auto& r : rows)
    out << format_text("%5d %6s %10s %6d %13s %9s %10s %12s\n", r["case"].get<int>(), cell(r["stage"], "%.0f").c_str(),
                       cell(r["x"], "%.4g").c_str(), r["n"].get<int>(), cell(r["sd"], "%.6g").c_str(),
                       cell(r["critical_value"], "%.4g").c_str(), cell(r["n_needed"], "%.0f").c_str(),
                       cell(r["cpu_seconds"], "%.0f").c_str());
}

}  // namespace sdem
