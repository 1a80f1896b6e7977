#include "ensemble/analysis/export.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/store/inspect.hpp"
#include "ensemble/store/queries.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

namespace sdem {
namespace {

using RowValues = std::map<std::pair<int, int>, std::map<std::string, double>>;

// 17 significant digits: the double's bits survive the text.
std::string full(double v) { return std::isfinite(v) ? format_text("%.17g", v) : std::string(); }

std::string parameter_text(const nlohmann::json& v) {
  if (v.is_null()) return {};
  return v.is_string() ? v.get<std::string>() : v.dump();
}

}  // namespace

std::pair<int, double> parse_grid_point(const std::string& at, bool stage_required) {
  const auto bad = [&] {
    return InputError("--at: '" + at + "' must be " + (stage_required ? "STAGE:X" : "X or STAGE:X") +
                      ", a grid point of the axial strain (of stage STAGE, counted from 0), e.g. " +
                      (stage_required ? "1:0.1" : "0.1 or 1:0.1"));
  };
  const auto colon = at.find(':');
  if (stage_required && colon == std::string::npos) throw bad();
  int stage = -1;
  char* end = nullptr;
  if (colon != std::string::npos) {
    const std::string s = at.substr(0, colon);
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || v < 0 || v > 1'000'000) throw bad();
    stage = static_cast<int>(v);
  }
  const std::string xs = colon == std::string::npos ? at : at.substr(colon + 1);
  const double x = std::strtod(xs.c_str(), &end);
  if (xs.empty() || *end != '\0' || !std::isfinite(x)) throw bad();
  return {stage, x};
}

void write_export(const ExportOptions& o, std::ostream& out) {
  if (o.format != "csv" && o.format != "json") throw InputError("--format: must be csv or json (got " + o.format + ")");
  std::vector<std::pair<int, double>> points;
  for (const std::string& a : o.at) points.push_back(parse_grid_point(a, false));
  auto db = open_results(o.db);
  const nlohmann::json study = nlohmann::json::parse(read_stored_study(*db, o.db).spec);
  int draws = 0;
  if (study.contains("replication")) draws = study["replication"].value("roughness_draws", 0);
  std::map<int, nlohmann::json> parameters;
  std::vector<std::string> pointers;  // in the order the cases first name them
  for (const auto& [c, p] : case_parameters(*db)) {
    parameters[c] = p;
    for (const auto& [k, v] : p.items())
      if (std::find(pointers.begin(), pointers.end(), k) == pointers.end()) pointers.push_back(k);
  }
  const std::vector<RealisationRow> rows = load_realisations(*db);
  const RowValues scalars = load_scalar_rows(*db);
  std::vector<std::string> scalar_names;  // the descriptors' order, then any other the database has
  std::set<std::string> present;
  for (const auto& [key, values] : scalars)
    for (const auto& [name, v] : values) present.insert(name);
  for (const ScalarQuantity& q : scalar_quantities())
    if (present.erase(q.name)) scalar_names.push_back(q.name);
  scalar_names.insert(scalar_names.end(), present.begin(), present.end());
  std::vector<RowValues> at_values;
  std::vector<std::string> record_names;
  for (const RecordQuantity& q : record_quantities()) record_names.push_back(q.name);
  for (std::size_t i = 0; i < points.size(); ++i) {
    at_values.push_back(load_records_at(*db, points[i].first, points[i].second));
    if (at_values.back().empty())
      throw InputError("--at: no realisation has a record at " + o.at[i] +
                       (points[i].first >= 0 ? "" : " in any stage") +
                       " (give a grid point of the study's record_every, e.g. what `sdem bands` lists as x)");
  }
  auto value_of = [](const RowValues& v, const std::pair<int, int>& key, const std::string& name) {
    const auto r = v.find(key);
    if (r == v.end()) return std::nan("");
    const auto it = r->second.find(name);
    return it == r->second.end() ? std::nan("") : it->second;
  };
  if (o.format == "json") {
    nlohmann::json all = nlohmann::json::array();
    for (const RealisationRow& r : rows) {
      const std::pair<int, int> key{r.case_index, r.replicate};
      nlohmann::json j = {{"case", r.case_index}};
      for (const std::string& p : pointers) j[p] = parameters[r.case_index].value(p, nlohmann::json());
      j["replicate"] = r.replicate;
      if (draws > 0) {
        j["packing"] = r.replicate / draws;
        j["roughness_draw"] = r.replicate % draws;
      }
      j["status"] = r.status;
      j["seed"] = r.seed;
      for (const std::string& n : scalar_names) j[n] = json_number(value_of(scalars, key, n));
      for (std::size_t i = 0; i < points.size(); ++i)
        for (const std::string& n : record_names) j[n + "@" + o.at[i]] = json_number(value_of(at_values[i], key, n));
      all.push_back(std::move(j));
    }
    out << all.dump(1) << '\n';
    return;
  }
  out << "case";
  for (const std::string& p : pointers) out << ',' << csv_field(p);
  out << ",replicate" << (draws > 0 ? ",packing,roughness_draw" : "") << ",status,seed";
  for (const std::string& n : scalar_names) out << ',' << csv_field(n);
  for (std::size_t i = 0; i < points.size(); ++i)
    for (const std::string& n : record_names) out << ',' << csv_field(n + "@" + o.at[i]);
  out << '\n';
  for (const RealisationRow& r : rows) {
    const std::pair<int, int> key{r.case_index, r.replicate};
    out << r.case_index;
    for (const std::string& p : pointers)
      out << ',' << csv_field(parameter_text(parameters[r.case_index].value(p, nlohmann::json())));
    out << ',' << r.replicate;
    if (draws > 0) out << ',' << r.replicate / draws << ',' << r.replicate % draws;
    out << ',' << r.status << ',' << r.seed;
    for (const std::string& n : scalar_names) out << ',' << full(value_of(scalars, key, n));
    for (std::size_t i = 0; i < points.size(); ++i)
      for (const std::string& n : record_names) out << ',' << full(value_of(at_values[i], key, n));
    out << '\n';
  }
}

}  // namespace sdem
