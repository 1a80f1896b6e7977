#pragma once
/// `sdem trend`: a quantity against one swept or designed parameter (docs/STATISTICS.md, "Trends").
///
/// Levels: the cases that share every other parameter form a group; per case of a group the
/// t-interval of the mean (as `summary`, clipped to the quantity's range) and the paired
/// differences against the group's baseline case (as `compare`).
///
/// Fit: a polynomial of the parameter over every case at once, with the replicate as a block (a
/// paired study gives replicate r the same specimen in every case): y = a_r + sum_k b_k u^k + e,
/// u the parameter (or its log10) centred and scaled to [-1, 1]; ordinary least squares, the
/// residual variance on N - rank degrees of freedom, and the pointwise t-band of the response
/// averaged over the blocks. Parameters a design varies besides this one are left in the
/// residual: the response is this parameter's, averaged over the others as the design spreads them.
#include "ensemble/stats/stats.hpp"

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace sdem {

/// What a trend is computed from.
struct TrendInput {
  std::string over;                             ///< the parameter's JSON pointer
  std::map<int, nlohmann::json> parameters;     ///< case -> its parameters (the cases table)
  std::map<int, std::map<int, double>> values;  ///< case -> replicate -> value
  Range range{};                                ///< the quantity's range by definition
  double level = 0.95;                          ///< confidence level
  int baseline = -1;   ///< a case: its value of `over` is each group's baseline; -1: the lowest
  int fit_degree = 0;  ///< polynomial degree of the fit; 0: no fit
  bool log_x = false;  ///< fit against log10 of the parameter
  bool blocks = true;  ///< the replicate as a block (paired studies)
};

struct TrendLevel {
  int case_index = 0;
  nlohmann::json value;    ///< the case's value of `over`
  SampleStats stats;       ///< of the case's values (clipped to the range)
  SampleStats difference;  ///< paired: this case - the group's baseline (n = 0 for the baseline itself)
};

struct TrendGroup {
  nlohmann::json parameters = nlohmann::json::object();  ///< the other parameters the group shares
  int baseline_case = -1;                                ///< -1: the group has no case at the baseline value
  std::vector<TrendLevel> levels;                        ///< by value of `over`, ascending
};

struct TrendFitPoint {
  double x = 0.0;  ///< the parameter [its unit]
  double fit = 0.0, lower = 0.0, upper = 0.0;
  bool clipped = false;
};

struct TrendFit {
  bool defined = false;
  std::string why;  ///< when undefined: what it lacks
  int degree = 0;
  bool log_x = false;
  bool blocks = true;
  std::size_t observations = 0, block_count = 0, distinct_x = 0;
  double dof = 0.0, residual_sd = 0.0;
  double centre = 0.0, scale = 1.0;  ///< u = (x - centre) / scale (x: log10 of the parameter with log_x)
  std::vector<double> coefficients, coefficient_sd, coefficient_lower, coefficient_upper;  ///< of u^1 .. u^degree
  std::vector<TrendFitPoint> points;  ///< the band at evenly spaced x over the data's range
};

struct Trend {
  std::string over;
  double level = 0.95;
  std::vector<TrendGroup> groups;  ///< by their first case index
  TrendFit fit;                    ///< defined only when asked (fit_degree > 0)
};

/// The points of the fit's band.
inline constexpr int kTrendFitPoints = 41;

/// Levels, differences and (when asked) the fit. InputError when `over` is not a parameter of
/// any case, when a fit is asked of a parameter that is not a number (or not positive with log_x),
/// or when `baseline` is not a case.
Trend compute_trend(const TrendInput& in);

/// CSV: the levels (`group,parameters,value,case,n,mean,sd,lower,upper,clipped,baseline_case,
/// n_pairs,difference,difference_sd,difference_lower,difference_upper`), or with a fit its band
/// (`value,fit,lower,upper,clipped`).
void write_trend_csv(const Trend& t, std::ostream& out);
/// JSON: both, with the fit's coefficients and method.
nlohmann::json trend_json(const Trend& t);

}  // namespace sdem
