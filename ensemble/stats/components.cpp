#include "ensemble/stats/components.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>

#include <algorithm>
#include <cmath>

namespace sdem {
namespace {

double chi2(double p, double dof) {
  return boost::math::quantile(boost::math::chi_squared_distribution<double>(dof), p);
}
double fisher(double p, double d1, double d2) {
  return boost::math::quantile(boost::math::fisher_f_distribution<double>(d1, d2), p);
}

}  // namespace

double VarianceComponents::between_share() const {
  const double total = between + within;
  return total > 0.0 ? between / total : 0.0;
}

VarianceComponents nested_components(const std::vector<std::vector<double>>& values, double level) {
  VarianceComponents out;
  std::size_t r = 0;
  for (const auto& p : values) r = std::max(r, p.size());
  std::vector<const std::vector<double>*> full;
  for (const auto& p : values) {
    const bool complete = p.size() == r && std::none_of(p.begin(), p.end(), [](double v) { return std::isnan(v); });
    if (complete)
      full.push_back(&p);
    else
      ++out.dropped;
  }
  const double P = static_cast<double>(full.size()), R = static_cast<double>(r);
  out.packings = static_cast<int>(full.size());
  out.draws = static_cast<int>(r);
  if (full.empty()) return out;
  std::vector<double> means;
  for (const auto* p : full) {
    double m = 0.0;
    for (double v : *p) m += v / R;
    means.push_back(m);
    out.mean += m / P;
  }
  if (full.size() < 2 || r < 2) return out;
  out.defined = true;
  double ss_b = 0.0, ss_w = 0.0;
  for (std::size_t k = 0; k < full.size(); ++k) {
    ss_b += R * (means[k] - out.mean) * (means[k] - out.mean);
    for (double v : *full[k]) ss_w += (v - means[k]) * (v - means[k]);
  }
  const double nu1 = P - 1.0, nu2 = P * (R - 1.0);
  out.ms_between = ss_b / nu1;
  out.ms_within = ss_w / nu2;
  const double a = (1.0 - level) / 2.0;
  // Within: nu2 MS_w / sigma_w^2 ~ chi^2(nu2), exact. Every draw equal: exactly 0 (a deterministic
  // run), an interval of one point.
  out.within_zero = std::all_of(full.begin(), full.end(), [](const std::vector<double>* p) {
    return std::all_of(p->begin(), p->end(), [&](double v) { return v == p->front(); });
  });
  if (out.within_zero) out.ms_within = ss_w = 0.0;  // the mean's round-off is not a spread
  out.within = out.ms_within;
  out.within_lower = ss_w / chi2(1.0 - a, nu2);
  out.within_upper = ss_w / chi2(a, nu2);
  // Between: the ANOVA estimate, and the modified large-sample interval for
  // (theta_1 - theta_2) / R with theta_1 = E MS_b, theta_2 = E MS_w (Burdick & Graybill 1992,
  // section 3.3, after Graybill & Wang 1980).
  out.between_raw = (out.ms_between - out.ms_within) / R;
  out.between_truncated = out.between_raw < 0.0;
  out.between = std::max(0.0, out.between_raw);
  const double g1 = 1.0 - nu1 / chi2(1.0 - a, nu1), h1 = nu1 / chi2(a, nu1) - 1.0;
  const double g2 = 1.0 - nu2 / chi2(1.0 - a, nu2), h2 = nu2 / chi2(a, nu2) - 1.0;
  const double f1 = fisher(1.0 - a, nu1, nu2), f2 = fisher(a, nu1, nu2);
  const double g12 = ((f1 - 1.0) * (f1 - 1.0) - g1 * g1 * f1 * f1 - h2 * h2) / f1;
  const double h12 = ((1.0 - f2) * (1.0 - f2) - h1 * h1 * f2 * f2 - g2 * g2) / f2;
  const double mb = out.ms_between, mw = out.ms_within, d = mb - mw;
  const double vl = g1 * g1 * mb * mb + h2 * h2 * mw * mw + g12 * mb * mw;
  const double vu = h1 * h1 * mb * mb + g2 * g2 * mw * mw + h12 * mb * mw;
  out.between_lower = std::max(0.0, (d - std::sqrt(std::max(0.0, vl))) / R);
  out.between_upper = std::max(0.0, (d + std::sqrt(std::max(0.0, vu))) / R);
  return out;
}

VarianceComponents components_by_replicate(const std::map<int, double>& by_replicate, int packings, int draws,
                                           double level) {
  std::vector<std::vector<double>> values(packings, std::vector<double>(draws, std::nan("")));
  for (const auto& [r, v] : by_replicate)
    if (r >= 0 && r < packings * draws) values[r / draws][r % draws] = v;
  return nested_components(values, level);
}

nlohmann::json components_json(const VarianceComponents& c) {
  auto number = [&](double v) { return c.defined && std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"packings", c.packings},
          {"draws", c.draws},
          {"dropped", c.dropped},
          {"between",
           {{"estimate", number(c.between)},
            {"raw", number(c.between_raw)},
            {"lower", number(c.between_lower)},
            {"upper", number(c.between_upper)},
            {"truncated", c.between_truncated}}},
          {"within",
           {{"estimate", number(c.within)},
            {"lower", number(c.within_lower)},
            {"upper", number(c.within_upper)},
            {"exactly_zero", c.within_zero}}},
          {"between_share", number(c.between_share())}};
}

}  // namespace sdem
