// The reader of a study's "design": a table of points, or a space-filling design over ranges.
#include "ensemble/study/design_reader.hpp"

#include "ensemble/study/reader.hpp"

#include <algorithm>
#include <cmath>

namespace sdem {

using nlohmann::json;

namespace {

// A pointer a design may set: valid, variable between cases, neither swept nor linked.
bool design_pointer(KeyReader& r, const StudySpec& s, const std::string& where, const std::string& key) {
  if (key.empty() || key[0] != '/' || !valid_pointer(key)) {
    r.error(where, "\"" + key + "\" must be a JSON pointer into the study, e.g. \"/roughness/relative\"");
    return false;
  }
  if (const std::string why = unsweepable(key); !why.empty()) {
    r.error(where, "\"" + key + "\" cannot vary between cases: " + why);
    return false;
  }
  for (const SweepParameter& p : s.sweep)
    if (p.path == key || p.path.rfind(key + "/", 0) == 0 || key.rfind(p.path + "/", 0) == 0) {
      r.error(where, "\"" + key + "\" is swept too (\"" + p.path + "\"); a key takes its values from one of the two");
      return false;
    }
  for (const auto& [target, source] : s.links)
    if (target == key || target.rfind(key + "/", 0) == 0 || key.rfind(target + "/", 0) == 0) {
      r.error(where, "\"" + key + "\" is linked (\"" + target + "\"); a key takes its values from one of the two");
      return false;
    }
  return true;
}

}  // namespace

// "design": a table of points, or a space-filling design over ranges (docs/STUDY.md, "design").
void read_design(KeyReader& r, const json& doc, StudySpec& s) {
  if (!doc.contains("design")) return;
  const json& d = doc.at("design");
  const std::string p = "/design";
  if (!d.is_object()) {
    r.error(
        p,
        "must be an object: {\"points\": [{\"/pointer\": value, ...}, ...]} or {\"kind\": \"sobol\", \"points\": N, "
        "\"ranges\": {\"/pointer\": [low, high], ...}}");
    return;
  }
  Design out;
  const bool table = d.contains("points") && d.at("points").is_array();
  for (const auto& [key, value] : d.items())
    if (table ? key != "points" : (key != "kind" && key != "points" && key != "ranges" && key != "scramble"))
      r.error(p + "/" + escape_pointer_token(key),
              table ? "unknown key: a table of points has only \"points\""
                    : "unknown key; a space-filling design has kind, points, ranges and scramble");
  if (table) {
    const json& points = d.at("points");
    if (points.empty()) r.error(p + "/points", "must hold at least one point");
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::string where = p + "/points/" + std::to_string(i);
      if (!points[i].is_object() || points[i].empty()) {
        r.error(where, "must be an object {\"/pointer\": value, ...}");
        continue;
      }
      bool ok = true;
      for (const auto& [key, value] : points[i].items()) ok = design_pointer(r, s, where, key) && ok;
      if (ok && i > 0 && points[0].is_object()) {
        bool same = points[i].size() == points[0].size();
        for (const auto& [key, value] : points[0].items()) same = same && points[i].contains(key);
        if (!same) r.error(where, "gives other keys than point 0; every point of a table sets the same keys");
      }
      out.table.push_back(points[i]);
    }
    std::int64_t cases = static_cast<std::int64_t>(out.table.size());
    for (const SweepParameter& sp : s.sweep) cases = std::min<std::int64_t>(cases * sp.values.size(), kMaxCases + 1);
    if (cases > kMaxCases)
      r.error(p + "/points", "the points in each case of the sweep make more than " + std::to_string(kMaxCases) +
                                 " cases, the most one study holds");
    s.design = std::move(out);
    return;
  }
  const std::vector<std::string> kinds = {"sobol", "halton", "latin-hypercube"};
  if (!d.contains("kind")) {
    r.error(p + "/kind", "missing: \"sobol\", \"halton\" or \"latin-hypercube\" (or give \"points\" as a table)");
    return;
  }
  const std::size_t kind = r.choice(d, p, "kind", 0, kinds);
  out.kind = kind == 0 ? Design::Kind::sobol : kind == 1 ? Design::Kind::halton : Design::Kind::latin_hypercube;
  if (!d.contains("points") || !d.at("points").is_number_integer() || d.at("points").get<std::int64_t>() < 1 ||
      d.at("points").get<std::int64_t>() > kMaxCases)
    r.error(p + "/points", "must be a whole number of points in [1, " + std::to_string(kMaxCases) + "]");
  else
    out.points = d.at("points").get<int>();
  if (d.contains("scramble")) {
    if (!d.at("scramble").is_boolean())
      r.error(p + "/scramble", "must be true or false");
    else
      out.scramble = d.at("scramble").get<bool>();
    if (out.scramble && out.kind != Design::Kind::sobol)
      r.error(p + "/scramble", "only a Sobol' design is scrambled (Halton and the Latin hypercube are not)");
  }
  const json ranges = d.value("ranges", json());
  if (!ranges.is_object() || ranges.empty()) {
    r.error(p + "/ranges",
            "must be an object {\"/pointer\": [low, high] or {\"range\": [low, high], \"scale\": \"log\"}}");
  } else {
    for (const auto& [key, value] : ranges.items()) {
      const std::string where = p + "/ranges/" + escape_pointer_token(key);
      if (!design_pointer(r, s, where, key)) continue;
      DesignRange range;
      range.path = key;
      json bounds = value;
      if (value.is_object()) {
        for (const auto& [k, v] : value.items())
          if (k != "range" && k != "scale")
            r.error(where + "/" + escape_pointer_token(k), "unknown key; use range and scale");
        bounds = value.value("range", json());
        const std::string scale = value.value("scale", json("linear")).is_string()
                                      ? value.value("scale", json("linear")).get<std::string>()
                                      : "";
        if (scale != "linear" && scale != "log") r.error(where + "/scale", "must be \"linear\" or \"log\"");
        range.log = scale == "log";
      }
      if (!bounds.is_array() || bounds.size() != 2 || !bounds[0].is_number() || !bounds[1].is_number() ||
          !std::isfinite(bounds[0].get<double>()) || !std::isfinite(bounds[1].get<double>()) ||
          !(bounds[0].get<double>() < bounds[1].get<double>())) {
        r.error(where, "must give a range [low, high] of two numbers with low < high");
        continue;
      }
      range.low = bounds[0].get<double>();
      range.high = bounds[1].get<double>();
      if (range.log && !(range.low > 0.0)) {
        r.error(where, "a log scale needs low > 0 (got " + bounds[0].dump() + ")");
        continue;
      }
      out.ranges.push_back(range);
    }
  }
  const std::size_t most = out.kind == Design::Kind::sobol    ? kMaxSobolDimensions
                           : out.kind == Design::Kind::halton ? 32
                                                              : 1000;
  const std::int64_t points = out.kind == Design::Kind::points ? 0 : out.points;
  std::int64_t cases = points;
  for (const SweepParameter& sp : s.sweep) cases = std::min<std::int64_t>(cases * sp.values.size(), kMaxCases + 1);
  if (cases > kMaxCases)
    r.error(p + "/points", std::to_string(points) + " points in each case of the sweep make more than " +
                               std::to_string(kMaxCases) + " cases, the most one study holds");
  if (out.ranges.size() > most)
    r.error(p + "/ranges", std::to_string(out.ranges.size()) + " parameters; a " + kinds[kind] +
                               " design takes at most " + std::to_string(most));
  s.design = std::move(out);
}

// "labels": {"/sweep/pointer": {"value": "label"}}, each value one of the sweep's (normalised to its text).
void read_labels(KeyReader& r, const nlohmann::json& doc, StudySpec& s) {
  using nlohmann::json;
  if (!doc.contains("labels")) return;
  const json& labels = doc.at("labels");
  if (!labels.is_object()) {
    r.error("/labels", "must be an object {\"/sweep/pointer\": {\"value\": \"label\", ...}, ...}");
    return;
  }
  for (const auto& [pointer, names] : labels.items()) {
    const std::string where = "/labels/" + escape_pointer_token(pointer);
    const auto swept =
        std::find_if(s.sweep.begin(), s.sweep.end(), [&](const SweepParameter& p) { return p.path == pointer; });
    if (swept == s.sweep.end()) {
      r.error(where, "\"" + pointer + "\" is not a key of the sweep: labels name the values of a swept key");
      continue;
    }
    if (!names.is_object()) {
      r.error(where, "must be an object {\"value\": \"label\", ...}, e.g. {\"0\": \"smooth\"}");
      continue;
    }
    for (const auto& [value_text, label] : names.items()) {
      const std::string at = where + "/" + escape_pointer_token(value_text);
      const json value = json::parse(value_text, nullptr, false);
      const json& v = value.is_discarded() ? json(value_text) : value;  // a string value may be written bare
      const auto it = std::find(swept->values.begin(), swept->values.end(), v);
      if (it == swept->values.end()) {
        std::string values;
        for (const json& x : swept->values) values += (values.empty() ? "" : ", ") + x.dump();
        r.error(at, "is not a value of the sweep's " + pointer + " (its values: " + values + ")");
        continue;
      }
      if (!label.is_string() || label.get<std::string>().empty() || label.get<std::string>().size() > 80) {
        r.error(at, "must be a label of 1 to 80 characters");
        continue;
      }
      s.labels[pointer][it->dump()] = label;
    }
  }
}

}  // namespace sdem
