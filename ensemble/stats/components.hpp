#pragma once
/// Variance components of a nested replication (docs/STATISTICS.md, "Variance components"): the
/// one-way random-effects model y_pd = mu + a_p + e_pd of P packings with R roughness draws each,
/// a_p ~ (0, sigma_b^2) between packings, e_pd ~ (0, sigma_w^2) between the draws of one packing
/// (a DEM run is deterministic: there is no other residual). ANOVA (method-of-moments)
/// estimates; the within interval exact (chi-square), the between interval the modified
/// large-sample interval of Graybill & Wang (1980) as given by Burdick & Graybill (1992).
#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace sdem {

struct VarianceComponents {
  int packings = 0;          ///< P: packings with every draw done (the balanced part used)
  int draws = 0;             ///< R
  int dropped = 0;           ///< packings left out: one of their draws failed or is not run
  double mean = 0.0;         ///< grand mean
  double ms_between = 0.0;   ///< R sum_p (ybar_p - ybar)^2 / (P - 1)
  double ms_within = 0.0;    ///< sum_pd (y_pd - ybar_p)^2 / (P (R - 1))
  double between = 0.0;      ///< sigma_b^2 estimate, (MS_b - MS_w) / R, 0 when that is negative
  double between_raw = 0.0;  ///< (MS_b - MS_w) / R, possibly negative
  double between_lower = 0.0, between_upper = 0.0;
  double within = 0.0;  ///< sigma_w^2 estimate, MS_w
  double within_lower = 0.0, within_upper = 0.0;
  bool between_truncated = false;  ///< the raw estimate was negative: reported as 0
  bool within_zero = false;        ///< every draw of every packing gave the same value: exactly 0, interval [0, 0]
  bool defined = false;            ///< P >= 2 and R >= 2
  /// The share of the total variance between packings, sigma_b^2 / (sigma_b^2 + sigma_w^2).
  double between_share() const;
};

/// The components from values[p][d] (packing p, draw d; NaN: not done). Only packings with all R
/// draws enter (`dropped` counts the others). `level` is the confidence level of both intervals.
VarianceComponents nested_components(const std::vector<std::vector<double>>& values, double level = 0.95);

/// The same from values by replicate (replicate -> value), replicate r being packing r / draws
/// with draw r mod draws.
VarianceComponents components_by_replicate(const std::map<int, double>& by_replicate, int packings, int draws,
                                           double level = 0.95);

/// {"packings", "draws", "dropped", "between": {"estimate", "raw", "lower", "upper", "truncated"},
/// "within": {"estimate", "lower", "upper", "exactly_zero"}, "between_share"}; null where undefined.
nlohmann::json components_json(const VarianceComponents& c);

}  // namespace sdem
