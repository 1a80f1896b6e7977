#include "ensemble/stats/bands.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/stats/conformal.hpp"
#include "ensemble/stats/simultaneous.hpp"
#include "ensemble/stats/stats.hpp"
#include "ensemble/store/queries.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <set>

namespace sdem {

BandKind parse_band_kind(const std::string& k, const std::string& option) {
  if (k == "mean") return BandKind::mean;
  if (k == "prediction") return BandKind::prediction;
  if (k == "simultaneous") return BandKind::simultaneous;
  if (k == "conformal") return BandKind::conformal;
  throw InputError(option + ": must be mean, prediction, simultaneous or conformal (got " + k + ")");
}

const char* to_string(BandKind k) {
  switch (k) {
    case BandKind::mean:
      return "mean";
    case BandKind::prediction:
      return "prediction";
    case BandKind::simultaneous:
      return "simultaneous";
    case BandKind::conformal:
      return "conformal";
  }
  return "mean";
}

double BandBlock::max_half_width() const {
  // Lone points (n < 2: the ends of stress-ended legs, one realisation each) do not count once
  // other points have a band.
  const bool lone_only = std::none_of(points.begin(), points.end(), [](const BandPoint& p) { return p.n >= 2; });
  double w = 0.0;
  for (const BandPoint& p : points) {
    if (p.n < 2 && !lone_only) continue;
    if (std::isnan(p.lower)) return kUndefined;
    w = std::max(w, 0.5 * (p.upper - p.lower));
  }
  return w;
}

double BandBlock::max_abs_mean() const {
  double m = 0.0;
  for (const BandPoint& p : points) m = std::max(m, std::abs(p.mean));
  return m;
}

void check_record_quantity(const std::string& quantity) {
  if (find_record_quantity(quantity)) return;
  throw InputError("--quantity: unknown quantity '" + quantity + "'; use one of " + record_quantity_list());
}

void check_level(double level, const std::string& option) {
  if (!(level > 0.0 && level < 1.0))
    throw InputError(option + ": must be in (0, 1), e.g. 0.95 (got " + to_text(level) + ")");
}

namespace {

BandBlock band_of_points(const CurveBlock& curve, BandKind kind, double level);

}  // namespace

// Points that only one realisation reached (the end of a leg that stops at a stress sits at that
// realisation's own strain) keep undefined intervals and stay out of the band's critical value,
// so that they do not void the band of the points every realisation shares.
BandBlock band_of(const CurveBlock& curve, BandKind kind, double level) {
  CurveBlock shared = curve, lone = curve;
  shared.x.clear();
  shared.values.clear();
  lone.x.clear();
  lone.values.clear();
  for (std::size_t j = 0; j < curve.x.size(); ++j) {
    CurveBlock& to = curve.values[j].size() >= 2 ? shared : lone;
    to.x.push_back(curve.x[j]);
    to.values.push_back(curve.values[j]);
  }
  if (shared.x.empty() || lone.x.empty()) return band_of_points(curve, kind, level);
  BandBlock out = band_of_points(shared, kind, level);
  for (std::size_t j = 0; j < lone.x.size(); ++j) {
    std::vector<double> v;
    for (const auto& [r, value] : lone.values[j]) v.push_back(value);
    const SampleStats st = sample_stats(v, level);
    out.points.push_back({lone.x[j], st.n, st.mean, kUndefined, kUndefined, kUndefined});
  }
  std::sort(out.points.begin(), out.points.end(), [](const BandPoint& a, const BandPoint& b) { return a.x < b.x; });
  return out;
}

namespace {

// The split-conformal band over the complete replicates (conformal.hpp): the even replicates
// train, the odd ones calibrate (docs/STATISTICS.md, "Conformal band").
BandBlock conformal_block(const CurveBlock& curve, const std::set<int>& complete, double level, BandBlock out) {
  std::vector<int> train, calibrate;
  for (int r : complete) (r % 2 == 0 ? train : calibrate).push_back(r);
  const auto points = static_cast<Eigen::Index>(curve.x.size());
  Eigen::MatrixXd t(static_cast<Eigen::Index>(train.size()), points),
      c(static_cast<Eigen::Index>(calibrate.size()), points);
  for (Eigen::Index j = 0; j < points; ++j) {
    Eigen::Index it = 0, ic = 0;
    for (const auto& [r, value] : curve.values[j]) {
      if (!complete.count(r)) continue;
      if (r % 2 == 0)
        t(it++, j) = value;
      else
        c(ic++, j) = value;
    }
  }
  const ConformalBand b = conformal_band(t, c, level);
  out.training = b.training;
  out.calibration = b.calibration;
  out.critical_value = b.defined ? b.radius : kUndefined;
  out.method = b.defined ? "split-conformal" : "";
  for (std::size_t j = 0; j < out.points.size(); ++j) {
    out.points[j].lower = b.defined ? b.lower[j] : kUndefined;
    out.points[j].upper = b.defined ? b.upper[j] : kUndefined;
  }
  return out;
}

BandBlock band_of_points(const CurveBlock& curve, BandKind kind, double level) {
  BandBlock out;
  out.case_index = curve.case_index;
  out.stage = curve.stage;
  std::size_t n_min = std::numeric_limits<std::size_t>::max();
  std::vector<double> v;
  for (std::size_t j = 0; j < curve.x.size(); ++j) {
    v.clear();
    for (const auto& [r, value] : curve.values[j]) v.push_back(value);
    const SampleStats s = sample_stats(v, level);
    out.points.push_back({curve.x[j], s.n, s.mean, s.sd, s.lower, s.upper});
    n_min = std::min(n_min, s.n);
  }
  out.critical_value = kUndefined;
  if (out.points.empty() || n_min < 2) {
    // Points with n < 2 keep undefined intervals; the others keep their pointwise ones.
    if (kind != BandKind::mean) {
      for (BandPoint& p : out.points) p.lower = p.upper = kUndefined;
    }
    return out;
  }
  if (kind == BandKind::mean) {
    out.method = "pointwise-t";
    out.critical_value = student_t_quantile(level, n_min - 1.0);
    return out;
  }
  if (kind == BandKind::prediction) {
    out.method = "prediction-t";
    out.critical_value = student_t_quantile(level, n_min - 1.0);
    for (BandPoint& p : out.points) {
      const double half = student_t_quantile(level, p.n - 1.0) * p.sd * std::sqrt(1.0 + 1.0 / p.n);
      p.lower = p.mean - half;
      p.upper = p.mean + half;
    }
    return out;
  }
  // Simultaneous and conformal: the replicates present at every point.
  std::set<int> complete;
  for (const auto& [r, value] : curve.values[0]) complete.insert(r);
  for (const auto& point : curve.values) {
    std::set<int> here;
    for (const auto& [r, value] : point)
      if (complete.count(r)) here.insert(r);
    complete.swap(here);
  }
  if (kind == BandKind::conformal) return conformal_block(curve, complete, level, std::move(out));
  // Simultaneous: the points with a real spread.
  const std::vector<int> reps(complete.begin(), complete.end());
  std::vector<std::size_t> columns;
  std::vector<double> column(reps.size());
  for (std::size_t j = 0; j < curve.values.size(); ++j) {
    std::size_t i = 0;
    for (const auto& [r, value] : curve.values[j])
      if (complete.count(r)) column[i++] = value;
    if (!zero_spread(column.data(), column.size())) columns.push_back(j);
  }
  CriticalValue c;
  if (reps.size() >= 2 && !columns.empty()) {
    Eigen::MatrixXd y(reps.size(), columns.size());
    for (std::size_t k = 0; k < columns.size(); ++k) {
      std::size_t i = 0;
      for (const auto& [r, value] : curve.values[columns[k]])
        if (complete.count(r)) y(static_cast<Eigen::Index>(i++), static_cast<Eigen::Index>(k)) = value;
    }
    c = simultaneous_critical_value(y, level);
  } else {  // every point without spread (or too few complete curves): the widest valid choice
    c = simultaneous_critical_value(static_cast<int>(n_min), static_cast<int>(curve.x.size()), 1e300, level);
  }
  out.method = c.method;
  out.critical_value = c.value;
  for (BandPoint& p : out.points) {
    const double half = c.value * p.sd / std::sqrt(static_cast<double>(p.n));
    p.lower = p.mean - half;
    p.upper = p.mean + half;
  }
  return out;
}

}  // namespace

BandSet make_bands(const std::string& quantity, double level, BandKind kind, std::map<int, CaseInfo> cases,
                   const std::vector<CurveBlock>& curves, std::optional<int> stage) {
  BandSet out;
  out.quantity = quantity;
  out.kind = kind;
  out.level = level;
  out.cases = std::move(cases);
  const RecordQuantity* q = find_record_quantity(quantity);
  for (const CurveBlock& curve : curves) {
    if (stage && curve.stage != *stage) continue;
    out.blocks.push_back(band_of(curve, kind, level));
    if (q)
      for (BandPoint& p : out.blocks.back().points) p.clipped = clip_to_range(p.lower, p.upper, q->range);
  }
  return out;
}

std::vector<std::string> band_warnings(const BandSet& bands) {
  std::vector<std::string> out;
  for (const std::string& w : completeness_warnings(bands.cases, bands.scope)) out.push_back(w);
  for (const auto& [c, info] : bands.cases)
    if (info.failed > 0)
      out.push_back("case " + std::to_string(c) + ": " + std::to_string(info.failed) + " of " +
                    std::to_string(info.done + info.failed) + " realisation(s) failed; the band is over the " +
                    std::to_string(info.done) +
                    " done ones, and failures can bias it (sdem summary lists their reasons)");
  for (const BandBlock& b : bands.blocks) {
    const std::size_t needed = conformal_min_calibration(bands.level);
    if (bands.kind == BandKind::conformal && b.method.empty() && b.calibration + b.training >= 2)
      out.push_back("case " + std::to_string(b.case_index) + " stage " + std::to_string(b.stage) +
                    ": the conformal band is undefined: " + std::to_string(b.calibration) +
                    " calibration curve(s) (the odd replicates of " + std::to_string(b.calibration + b.training) +
                    " complete realisations); a " + format_text("%g", 100.0 * bands.level) + " % band needs at least " +
                    std::to_string(needed) + ", about " + std::to_string(2 * needed) +
                    " realisations: raise realisations and run again (only the new ones run)");
    const auto lone = std::count_if(b.points.begin(), b.points.end(), [](const BandPoint& p) { return p.n < 2; });
    if (lone == 0) continue;
    const std::string block = "case " + std::to_string(b.case_index) + " stage " + std::to_string(b.stage);
    if (static_cast<std::size_t>(lone) == b.points.size())
      out.push_back(block +
                    ": one realisation only: intervals are undefined (empty in CSV, null in JSON); run at least 2");
    else  // the ends of a leg that stops at a stress: each realisation's own strain
      out.push_back(block + ": " + std::to_string(lone) +
                    " point(s) with one realisation (where a leg ending at a stress stopped): intervals undefined "
                    "there, the band holds the other points");
  }
  return out;
}

void write_bands(const BandSet& bands, const std::string& format, std::ostream& out, std::ostream& warnings) {
  if (format != "csv" && format != "json") throw InputError("--format: must be csv or json (got " + format + ")");
  for (const std::string& w : band_warnings(bands)) warnings << "sdem: warning: " << w << '\n';
  if (format == "csv") {
    out << "case,stage,x,n,mean,sd,lower,upper,clipped\n";
    for (const BandBlock& b : bands.blocks)
      for (const BandPoint& p : b.points)
        out << b.case_index << ',' << b.stage << ',' << csv_number(p.x) << ',' << p.n << ',' << csv_number(p.mean)
            << ',' << csv_number(p.sd) << ',' << csv_number(p.lower) << ',' << csv_number(p.upper) << ','
            << (p.clipped ? 1 : 0) << '\n';
    return;
  }
  nlohmann::json cases = nlohmann::json::array();
  for (const BandBlock& b : bands.blocks) {
    const auto info = bands.cases.find(b.case_index);
    nlohmann::json points = nlohmann::json::array();
    for (const BandPoint& p : b.points)
      points.push_back({{"x", p.x},
                        {"n", p.n},
                        {"mean", json_number(p.mean)},
                        {"sd", json_number(p.sd)},
                        {"lower", json_number(p.lower)},
                        {"upper", json_number(p.upper)},
                        {"clipped", p.clipped}});
    nlohmann::json params = nlohmann::json::object();
    if (info != bands.cases.end()) params = nlohmann::json::parse(info->second.parameters);
    cases.push_back({{"case", b.case_index},
                     {"stage", b.stage},
                     {"parameters", params},
                     {"done", info != bands.cases.end() ? info->second.done : 0},
                     {"failed", info != bands.cases.end() ? info->second.failed : 0},
                     {"asked", info != bands.cases.end() && info->second.asked >= 0 ? nlohmann::json(info->second.asked)
                                                                                    : nlohmann::json()},
                     {"not_run", info != bands.cases.end() ? info->second.not_run() : 0},
                     {"method", b.method.empty() ? nlohmann::json() : nlohmann::json(b.method)},
                     {"critical_value", json_number(b.critical_value)},
                     {"points", points}});
    if (bands.kind == BandKind::conformal) {
      cases.back()["training"] = b.training;
      cases.back()["calibration"] = b.calibration;
    }
  }
  out << nlohmann::json(
             {{"quantity", bands.quantity}, {"kind", to_string(bands.kind)}, {"level", bands.level}, {"cases", cases}})
             .dump(2)
      << '\n';
}

}  // namespace sdem
