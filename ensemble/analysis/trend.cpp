#include "ensemble/analysis/trend.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/store/inspect.hpp"
#include "ensemble/store/queries.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>

namespace sdem {
namespace {

// "STAGE:X" of --at: a stage index and a strain.
std::pair<int, double> parse_at(const std::string& at) {
  const auto colon = at.find(':');
  char* end = nullptr;
  const std::string stage = at.substr(0, colon);
  const long s = std::strtol(stage.c_str(), &end, 10);
  const bool stage_ok = colon != std::string::npos && !stage.empty() && *end == '\0' && s >= 0;
  const std::string x = colon == std::string::npos ? std::string() : at.substr(colon + 1);
  const double v = std::strtod(x.c_str(), &end);
  if (!stage_ok || x.empty() || *end != '\0' || !std::isfinite(v))
    throw InputError("--at: must be STAGE:X, a stage index and a grid point of its axial strain, e.g. 1:0.1 (got '" +
                     at + "')");
  return {static_cast<int>(s), v};
}

// The values of a recorded quantity at one exact grid point, by case and replicate.
std::map<int, std::map<int, double>> values_at(sql::Database& db, const std::string& quantity, const std::string& at) {
  const auto [stage, x] = parse_at(at);
  std::map<int, std::map<int, double>> out;
  double lo = NAN, hi = NAN, nearest = NAN;
  bool stage_seen = false;
  for (const CurveBlock& b : load_curves(db, quantity)) {
    if (b.stage != stage) continue;
    stage_seen = true;
    for (std::size_t i = 0; i < b.x.size(); ++i) {
      const double xi = b.x[i];
      if (!(lo <= xi)) lo = xi;
      if (!(hi >= xi)) hi = xi;
      if (std::isnan(nearest) || std::abs(xi - x) < std::abs(nearest - x)) nearest = xi;
      if (std::abs(xi - x) <= 1e-9 * std::max(1.0, std::abs(x)))
        for (const auto& [r, value] : b.values[i]) out[b.case_index][r] = value;
    }
  }
  if (!stage_seen)
    throw InputError("--at: no records of " + quantity + " in stage " + std::to_string(stage) +
                     " (the stage index counts the study's stages from 0)");
  if (out.empty())
    throw InputError("--at: " + csv_number(x) + " is not a grid point of stage " + std::to_string(stage) +
                     " (its grid is " + csv_number(lo) + " to " + csv_number(hi) + "; the nearest point is " +
                     csv_number(nearest) + "): give an exact grid point, trend interpolates none");
  return out;
}

}  // namespace

Trend compute_trend(const TrendOptions& o) {
  check_level(o.level);
  if (o.format != "csv" && o.format != "json") throw InputError("--format: must be csv or json (got " + o.format + ")");
  auto db = open_results(o.db);
  TrendInput in;
  in.over = o.over;
  in.level = o.level;
  in.baseline = o.baseline;
  in.log_x = o.log_x;
  for (const auto& [c, p] : case_parameters(*db)) in.parameters[c] = p;
  const nlohmann::json study = nlohmann::json::parse(read_stored_study(*db, o.db).spec);
  in.blocks = study.value("paired", true);
  in.fit_degree = o.fit_degree.value_or(study.contains("design") ? 2 : 0);
  if (const RecordQuantity* q = find_record_quantity(o.quantity)) {
    if (o.at.empty())
      throw InputError("--at: " + o.quantity + " is recorded along the strain: give the grid point, --at STAGE:X");
    in.range = q->range;
    in.values = values_at(*db, o.quantity, o.at);
  } else {
    if (!o.at.empty())
      throw InputError("--at: " + o.quantity + " is a scalar (one value per realisation): leave out --at");
    const ScalarQuantity* s = find_scalar_quantity(o.quantity);
    in.values = load_scalar(*db, o.quantity);
    if (!s && in.values.empty())
      throw InputError("--quantity: '" + o.quantity +
                       "' is neither a recorded quantity nor a scalar of this database (" + quantity_list() + ")");
    in.range = s ? s->range : Range::real;
  }
  return compute_trend(in);
}

void write_trend(const TrendOptions& o, std::ostream& out) {
  const Trend t = compute_trend(o);
  if (o.format == "json")
    out << trend_json(t).dump(2) << '\n';
  else
    write_trend_csv(t, out);
}

}  // namespace sdem
