#include "ensemble/analysis/trend.hpp"

#include "ensemble/analysis/export.hpp"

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

// The values of a recorded quantity at one exact grid point, by case and replicate.
std::map<int, std::map<int, double>> values_at(sql::Database& db, const std::string& quantity, const std::string& at) {
  const auto [stage, x] = parse_grid_point(at, true);
  std::map<int, std::map<int, double>> out;
  for (const auto& [key, values] : load_records_at(db, stage, x))  // the point by SQL
    if (const auto it = values.find(quantity); it != values.end()) out[key.first][key.second] = it->second;
  if (!out.empty()) return out;
  // Not a grid point: the stage's grid, for the message.
  double lo = NAN, hi = NAN, nearest = NAN;
  bool stage_seen = false;
  for (const CurveBlock& b : load_curves(db, quantity)) {
    if (b.stage != stage) continue;
    stage_seen = true;
    for (const double xi : b.x) {
      if (!(lo <= xi)) lo = xi;
      if (!(hi >= xi)) hi = xi;
      if (std::isnan(nearest) || std::abs(xi - x) < std::abs(nearest - x)) nearest = xi;
    }
  }
  if (!stage_seen)
    throw InputError("--at: no records of " + quantity + " in stage " + std::to_string(stage) +
                     " (the stage index counts the study's stages from 0)");
  throw InputError("--at: " + csv_number(x) + " is not a grid point of stage " + std::to_string(stage) +
                   " (its grid is " + csv_number(lo) + " to " + csv_number(hi) + "; the nearest point is " +
                   csv_number(nearest) + "): give an exact grid point, trend interpolates none");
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
