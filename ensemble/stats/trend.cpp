#include "ensemble/stats/trend.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/stats/bands.hpp"
#include "ensemble/stats/compare.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <set>

namespace sdem {
namespace {

// A case's values, in replicate order.
std::vector<double> values_of(const std::map<int, double>& by_replicate) {
  std::vector<double> v;
  for (const auto& [r, value] : by_replicate) v.push_back(value);
  return v;
}

// The cases by the other parameters they share, each group's cases by value of `over`.
std::vector<TrendGroup> group_cases(const TrendInput& in) {
  std::map<std::string, TrendGroup> by_key;
  std::vector<std::string> order;
  for (const auto& [c, p] : in.parameters) {
    if (!p.contains(in.over)) continue;
    nlohmann::json others = p;
    others.erase(in.over);
    const std::string key = others.dump();
    auto [it, added] = by_key.try_emplace(key);
    if (added) {
      order.push_back(key);
      it->second.parameters = others;
    }
    TrendLevel l;
    l.case_index = c;
    l.value = p.at(in.over);
    const auto v = in.values.find(c);
    l.stats = sample_stats(v == in.values.end() ? std::vector<double>{} : values_of(v->second), in.level);
    l.stats.clipped = clip_to_range(l.stats.lower, l.stats.upper, in.range);
    it->second.levels.push_back(l);
  }
  std::vector<TrendGroup> out;
  for (const std::string& k : order) {
    TrendGroup g = by_key.at(k);
    std::stable_sort(g.levels.begin(), g.levels.end(),
                     [](const TrendLevel& a, const TrendLevel& b) { return a.value < b.value; });
    out.push_back(std::move(g));
  }
  return out;
}

// Each group's baseline (the case at the baseline value) and the paired differences against it,
// exactly as `compare` computes them.
void add_differences(const TrendInput& in, std::vector<TrendGroup>& groups) {
  PairedValues values;
  for (const auto& [c, v] : in.values) values[{0, 0.0}][c] = v;
  for (TrendGroup& g : groups) {
    if (g.levels.empty()) continue;
    const nlohmann::json base = in.baseline >= 0 ? in.parameters.at(in.baseline).at(in.over) : g.levels.front().value;
    for (const TrendLevel& l : g.levels)
      if (l.value == base) g.baseline_case = l.case_index;
    if (g.baseline_case < 0) continue;
    for (TrendLevel& l : g.levels)
      if (l.case_index != g.baseline_case)
        l.difference = paired_differences(values, g.baseline_case, l.case_index, in.level, false).points.at(0).stats;
  }
}

double parameter_number(const nlohmann::json& v, const TrendInput& in, int c) {
  if (!v.is_number())
    throw InputError("--fit: the parameter " + in.over + " of case " + std::to_string(c) + " is " + v.dump() +
                     ", not a number: a fit needs a numeric parameter (leave out --fit for the levels)");
  const double x = v.get<double>();
  if (in.log_x && !(x > 0.0))
    throw InputError("--log-x: the parameter " + in.over + " of case " + std::to_string(c) + " is " + v.dump() +
                     ": its log10 needs values > 0 (leave out --log-x)");
  return in.log_x ? std::log10(x) : x;
}

// Least squares with the replicate as a block (the header says the model).
TrendFit fit_trend(const TrendInput& in) {
  TrendFit f;
  f.degree = in.fit_degree;
  f.log_x = in.log_x;
  f.blocks = in.blocks;
  struct Observation {
    double x, y;
    int block;
  };
  std::vector<Observation> obs;
  std::map<int, int> block_of;  // replicate -> column
  std::set<double> xs;
  for (const auto& [c, by_replicate] : in.values) {
    const auto p = in.parameters.find(c);
    if (p == in.parameters.end() || !p->second.contains(in.over)) continue;
    const double x = parameter_number(p->second.at(in.over), in, c);
    for (const auto& [r, y] : by_replicate) {
      if (!std::isfinite(y)) continue;
      const int b = in.blocks ? r : 0;
      block_of.try_emplace(b, static_cast<int>(block_of.size()));
      obs.push_back({x, y, b});
      xs.insert(x);
    }
  }
  f.observations = obs.size();
  f.block_count = block_of.size();
  f.distinct_x = xs.size();
  if (xs.size() <= static_cast<std::size_t>(f.degree)) {
    f.why = "a polynomial of degree " + std::to_string(f.degree) + " needs more than " + std::to_string(f.degree) +
            " distinct values of " + in.over + " (the data have " + std::to_string(xs.size()) + ")";
    return f;
  }
  f.centre = 0.5 * (*xs.begin() + *xs.rbegin());
  f.scale = 0.5 * (*xs.rbegin() - *xs.begin());
  const auto B = static_cast<Eigen::Index>(block_of.size()), D = static_cast<Eigen::Index>(f.degree);
  const auto N = static_cast<Eigen::Index>(obs.size());
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(N, B + D);
  Eigen::VectorXd y(N);
  for (Eigen::Index i = 0; i < N; ++i) {
    X(i, block_of.at(obs[i].block)) = 1.0;
    const double u = (obs[i].x - f.centre) / f.scale;
    for (Eigen::Index k = 0; k < D; ++k) X(i, B + k) = std::pow(u, static_cast<double>(k + 1));
    y(i) = obs[i].y;
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  const auto rank = qr.rank();
  f.dof = static_cast<double>(N - rank);
  if (rank < B + D || f.dof < 1.0) {
    f.why = "too few observations (" + std::to_string(N) + ") for " + std::to_string(B) + " block(s) and degree " +
            std::to_string(D) + ": no residual degrees of freedom";
    return f;
  }
  const Eigen::VectorXd beta = qr.solve(y);
  const double rss = (y - X * beta).squaredNorm();
  const double s2 = rss / f.dof;
  f.residual_sd = std::sqrt(s2);
  const Eigen::MatrixXd cov = s2 * (X.transpose() * X).ldlt().solve(Eigen::MatrixXd::Identity(B + D, B + D));
  const double t = student_t_quantile(in.level, f.dof);
  for (Eigen::Index k = 0; k < D; ++k) {
    const double b = beta(B + k), sd = std::sqrt(std::max(0.0, cov(B + k, B + k)));
    f.coefficients.push_back(b);
    f.coefficient_sd.push_back(sd);
    f.coefficient_lower.push_back(b - t * sd);
    f.coefficient_upper.push_back(b + t * sd);
  }
  // The response averaged over the blocks: the blocks' mean plus the polynomial.
  for (int j = 0; j < kTrendFitPoints; ++j) {
    const double u = -1.0 + 2.0 * j / (kTrendFitPoints - 1);
    Eigen::VectorXd c = Eigen::VectorXd::Zero(B + D);
    c.head(B).setConstant(1.0 / static_cast<double>(B));
    for (Eigen::Index k = 0; k < D; ++k) c(B + k) = std::pow(u, static_cast<double>(k + 1));
    TrendFitPoint p;
    const double xu = f.centre + f.scale * u;
    p.x = in.log_x ? std::pow(10.0, xu) : xu;
    p.fit = c.dot(beta);
    const double half = t * std::sqrt(std::max(0.0, c.dot(cov * c)));
    p.lower = p.fit - half;
    p.upper = p.fit + half;
    p.clipped = clip_to_range(p.lower, p.upper, in.range);
    f.points.push_back(p);
  }
  f.defined = true;
  return f;
}

nlohmann::json stats_json(const SampleStats& s) {
  return {{"n", s.n},
          {"mean", json_number(s.mean)},
          {"sd", json_number(s.sd)},
          {"lower", json_number(s.lower)},
          {"upper", json_number(s.upper)}};
}

}  // namespace

Trend compute_trend(const TrendInput& in) {
  check_level(in.level);
  bool found = false;
  std::set<std::string> pointers;
  for (const auto& [c, p] : in.parameters)
    for (const auto& [k, v] : p.items()) {
      pointers.insert(k);
      found = found || k == in.over;
    }
  if (!found) {
    std::string known;
    for (const std::string& k : pointers) known += (known.empty() ? "" : ", ") + k;
    throw InputError(
        "--over: " + in.over + " is not a swept or designed parameter of this study (" +
        (known.empty() ? std::string("it has none: a single case has no trend") : "its parameters: " + known) + ")");
  }
  if (in.baseline >= 0 && (!in.parameters.count(in.baseline) || !in.parameters.at(in.baseline).contains(in.over)))
    throw InputError("--baseline: no case " + std::to_string(in.baseline) + " with a value of " + in.over +
                     " in this database");
  if (in.fit_degree < 0 || in.fit_degree > 5)
    throw InputError("--fit: the polynomial degree must be 0 (no fit) to 5 (got " + std::to_string(in.fit_degree) +
                     ")");
  Trend t;
  t.over = in.over;
  t.level = in.level;
  t.groups = group_cases(in);
  add_differences(in, t.groups);
  if (in.fit_degree > 0) t.fit = fit_trend(in);
  return t;
}

void write_trend_csv(const Trend& t, std::ostream& out) {
  if (t.fit.degree > 0) {
    out << "value,fit,lower,upper,clipped\n";
    for (const TrendFitPoint& p : t.fit.points)
      out << csv_number(p.x) << ',' << csv_number(p.fit) << ',' << csv_number(p.lower) << ',' << csv_number(p.upper)
          << ',' << (p.clipped ? 1 : 0) << '\n';
    return;
  }
  out << "group,parameters,value,case,n,mean,sd,lower,upper,clipped,baseline_case,n_pairs,difference,difference_sd,"
         "difference_lower,difference_upper\n";
  for (std::size_t g = 0; g < t.groups.size(); ++g)
    for (const TrendLevel& l : t.groups[g].levels) {
      const SampleStats &s = l.stats, &d = l.difference;
      out << g << ',' << csv_field(t.groups[g].parameters.dump()) << ',' << csv_field(l.value.dump()) << ','
          << l.case_index << ',' << s.n << ',' << csv_number(s.mean) << ',' << csv_number(s.sd) << ','
          << csv_number(s.lower) << ',' << csv_number(s.upper) << ',' << (s.clipped ? 1 : 0) << ','
          << (t.groups[g].baseline_case >= 0 ? std::to_string(t.groups[g].baseline_case) : std::string()) << ',' << d.n
          << ',' << csv_number(d.mean) << ',' << csv_number(d.sd) << ',' << csv_number(d.lower) << ','
          << csv_number(d.upper) << '\n';
    }
}

nlohmann::json trend_json(const Trend& t) {
  nlohmann::json groups = nlohmann::json::array();
  for (const TrendGroup& g : t.groups) {
    nlohmann::json levels = nlohmann::json::array();
    for (const TrendLevel& l : g.levels) {
      nlohmann::json j = stats_json(l.stats);
      j["case"] = l.case_index;
      j["value"] = l.value;
      j["clipped"] = l.stats.clipped;
      j["constant"] = l.stats.n >= 2 && l.stats.sd == 0.0;
      if (l.case_index != g.baseline_case && g.baseline_case >= 0) j["difference"] = stats_json(l.difference);
      levels.push_back(j);
    }
    groups.push_back({{"parameters", g.parameters},
                      {"baseline_case", g.baseline_case >= 0 ? nlohmann::json(g.baseline_case) : nlohmann::json()},
                      {"levels", levels}});
  }
  nlohmann::json j = {{"over", t.over}, {"level", t.level}, {"groups", groups}};
  if (t.fit.degree == 0) return j;
  const TrendFit& f = t.fit;
  nlohmann::json fit = {{"degree", f.degree},
                        {"defined", f.defined},
                        {"log_x", f.log_x},
                        {"blocks", f.blocks},
                        {"observations", f.observations},
                        {"block_count", f.block_count},
                        {"distinct_values", f.distinct_x},
                        {"method", std::string("least squares of y = a_r + sum_k b_k u^k, u = (x - centre) / scale") +
                                       (f.blocks ? ", a_r per replicate (block)" : ", one intercept (unpaired)") +
                                       "; pointwise t-band of the response averaged over the blocks (Eigen QR)"}};
  if (!f.defined) {
    fit["why"] = f.why;
    j["fit"] = fit;
    return j;
  }
  fit["dof"] = f.dof;
  fit["residual_sd"] = f.residual_sd;
  fit["centre"] = f.centre;
  fit["scale"] = f.scale;
  nlohmann::json coefficients = nlohmann::json::array();
  for (std::size_t k = 0; k < f.coefficients.size(); ++k) {
    // b_k u^k = (b_k / scale^k) (x - centre)^k: the same coefficient per unit of the parameter.
    const double per_unit = std::pow(f.scale, -static_cast<double>(k + 1));
    coefficients.push_back({{"power", k + 1},
                            {"estimate", f.coefficients[k]},
                            {"sd", f.coefficient_sd[k]},
                            {"lower", f.coefficient_lower[k]},
                            {"upper", f.coefficient_upper[k]},
                            {"of_x",
                             {{"estimate", f.coefficients[k] * per_unit},
                              {"lower", f.coefficient_lower[k] * per_unit},
                              {"upper", f.coefficient_upper[k] * per_unit}}}});
  }
  fit["coefficients"] = coefficients;
  nlohmann::json points = nlohmann::json::array();
  for (const TrendFitPoint& p : f.points)
    points.push_back({{"value", p.x}, {"fit", p.fit}, {"lower", p.lower}, {"upper", p.upper}, {"clipped", p.clipped}});
  fit["points"] = points;
  j["fit"] = fit;
  return j;
}

}  // namespace sdem
