#include "ensemble/study/reader.hpp"

#include "engine/core/error.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/study/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <sstream>

namespace sdem {
namespace {

using nlohmann::json;

std::string show(const json& v) {
  std::string s = v.dump();
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

// Walks a JSON document, records problems with their JSON pointer.
class Reader {
 public:
  explicit Reader(std::vector<std::string>& errors) : errors_(errors) {}

  void error(const std::string& path, const std::string& what) { errors_.push_back(path + ": " + what); }

  // Checks that `v` is an object whose keys are all in `allowed`.
  bool object(const json& v, const std::string& path, const std::vector<std::string>& allowed) {
    if (!v.is_object()) {
      error(path.empty() ? "/" : path, "must be an object (got " + show(v) + ")");
      return false;
    }
    for (const auto& [key, value] : v.items()) {
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        error(path + "/" + key, "unknown key; allowed here: " + list);
      }
    }
    return true;
  }

  double number(const json& obj, const std::string& path, const std::string& key, double fallback,
                const std::function<bool(double)>& ok, const std::string& rule) {
    if (!obj.is_object() || !obj.contains(key)) return fallback;
    const json& v = obj.at(key);
    if (!v.is_number()) {
      error(path + "/" + key, "must be a number (got " + show(v) + ")");
      return fallback;
    }
    const double x = v.get<double>();
    if (!std::isfinite(x) || !ok(x)) {
      error(path + "/" + key, rule + " (got " + to_text(x) + ")");
      return fallback;
    }
    return x;
  }

  std::int64_t integer(const json& obj, const std::string& path, const std::string& key, std::int64_t fallback,
                       std::int64_t min, std::int64_t max) {
    if (!obj.is_object() || !obj.contains(key)) return fallback;
    const json& v = obj.at(key);
    if (!v.is_number_integer() && !v.is_number_unsigned()) {
      error(path + "/" + key, "must be an integer (got " + show(v) + ")");
      return fallback;
    }
    const auto x = v.get<std::int64_t>();
    if (x < min || x > max) {
      error(path + "/" + key,
            "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "] (got " + std::to_string(x) + ")");
      return fallback;
    }
    return x;
  }

  std::string text(const json& obj, const std::string& path, const std::string& key, const std::string& fallback) {
    if (!obj.is_object() || !obj.contains(key)) return fallback;
    const json& v = obj.at(key);
    if (!v.is_string()) {
      error(path + "/" + key, "must be a string (got " + show(v) + ")");
      return fallback;
    }
    return v.get<std::string>();
  }

  // A string from a fixed set of names.
  std::string choice(const json& obj, const std::string& path, const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& names) {
    const std::string s = text(obj, path, key, fallback);
    if (std::find(names.begin(), names.end(), s) == names.end()) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      error(path + "/" + key, "must be one of " + list + " (got \"" + s + "\")");
      return fallback;
    }
    return s;
  }

  bool boolean(const json& obj, const std::string& path, const std::string& key, bool fallback) {
    if (!obj.is_object() || !obj.contains(key)) return fallback;
    const json& v = obj.at(key);
    if (!v.is_boolean()) {
      error(path + "/" + key, "must be true or false (got " + show(v) + ")");
      return fallback;
    }
    return v.get<bool>();
  }

  const json& child(const json& obj, const std::string& key) {
    static const json empty = json::object();
    return obj.is_object() && obj.contains(key) ? obj.at(key) : empty;
  }

 private:
  std::vector<std::string>& errors_;
};

// Keys of the study as a whole, which one case cannot change: why, or "" when the key may vary.
std::string unsweepable(const std::string& pointer) {
  static const std::vector<std::pair<std::string, std::string>> fixed = {
      {"/name", "the study has one name"},
      {"/notes", "the study has one set of notes"},
      {"/seed", "every case draws from the study seed (paired replicates); give another study for another seed"},
      {"/realisations", "the number of replicates is the study's; use \"stopping\" to let cases stop at different n"},
      {"/database", "all cases go into the study's one database"},
      {"/paired", "pairing is a property of the design, for all cases at once"},
      {"/stopping", "the stopping rule is the study's"},
      {"/sweep", "a sweep cannot sweep itself"},
      {"/links", "the links are the study's"},
  };
  for (const auto& [key, why] : fixed)
    if (pointer == key || pointer.rfind(key + "/", 0) == 0) return why;
  return {};
}

// A JSON pointer as one token of another pointer (RFC 6901: ~ -> ~0, / -> ~1).
std::string escape_pointer_token(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
  return out;
}

auto positive = [](double x) { return x > 0.0; };
auto non_negative = [](double x) { return x >= 0.0; };

Material read_material(Reader& r, const json& v, const std::string& path, Material m) {
  // The rough law's parameters moved to "contact" (one set for spheres and walls, issue 14).
  const std::vector<std::string> moved = {"mu", "asperity_density", "asperity_radius"};
  r.object(v, path,
           {"density", "youngs_modulus", "poisson_ratio", "friction", "restitution", "rolling_friction", "mu",
            "asperity_density", "asperity_radius"});
  for (const std::string& key : moved)
    if (v.is_object() && v.contains(key))
      r.error(path + "/" + key,
              "the contact law's parameters are no longer material properties: write it as /contact/" + key +
                  " (one value for spheres and walls; docs/STUDY.md, \"contact\")");
  m.density = r.number(v, path, "density", m.density, positive, "must be > 0 kg/m^3");
  m.youngs_modulus = r.number(v, path, "youngs_modulus", m.youngs_modulus, positive, "must be > 0 Pa");
  m.poisson_ratio = r.number(
      v, path, "poisson_ratio", m.poisson_ratio, [](double x) { return x > -1.0 && x < 0.5; }, "must be in (-1, 0.5)");
  m.friction = r.number(v, path, "friction", m.friction, non_negative, "must be >= 0");
  m.restitution = r.number(
      v, path, "restitution", m.restitution, [](double x) { return x > 0.0 && x <= 1.0; }, "must be in (0, 1]");
  m.rolling_friction = r.number(v, path, "rolling_friction", m.rolling_friction, non_negative, "must be >= 0");
  return m;
}

// A law's parameters by name (Params::for_each_parameter): their keys, reading and writing.
struct ParameterKeys {
  std::vector<std::string>& keys;
  void number(const char* name, const double&, const char*) { keys.push_back(name); }
  template <class E, std::size_t N>
  void choice(const char* name, const E&, const std::array<std::string_view, N>&) {
    keys.push_back(name);
  }
};

struct ParameterReader {
  Reader& r;
  const json& v;
  const std::string& path;
  void number(const char* name, double& x, const char* unit) {
    x = r.number(
        v, path, name, x, [](double y) { return std::isfinite(y); }, std::string("must be a number [") + unit + "]");
  }
  template <class E, std::size_t N>
  void choice(const char* name, E& e, const std::array<std::string_view, N>& names) {
    const std::vector<std::string> list(names.begin(), names.end());
    const std::string got = r.choice(v, path, name, std::string(names[static_cast<std::size_t>(e)]), list);
    for (std::size_t i = 0; i < N; ++i)
      if (names[i] == got) e = static_cast<E>(i);
  }
};

struct ParameterWriter {
  json& out;
  void number(const char* name, const double& x, const char*) { out[name] = x; }
  template <class E, std::size_t N>
  void choice(const char* name, const E& e, const std::array<std::string_view, N>& names) {
    out[name] = std::string(names[static_cast<std::size_t>(e)]);
  }
};

// "contact": {"normal": law, "rolling": bool, and the law's own parameters}.
void read_contact(Reader& r, const json& contact, StudySpec& s, std::vector<std::string>& errors) {
  const std::string path = "/contact";
  const std::size_t before = errors.size();
  const std::string name = r.choice(contact, path, "normal", "rough-gw", normal_law_names());
  s.law = default_law_params(name, path + "/normal");
  std::vector<std::string> keys = {"normal", "rolling"};
  std::visit([&](auto& p) { p.for_each_parameter(p, ParameterKeys{keys}); }, s.law);
  std::vector<std::string> others;  // the other laws' keys: named in a clearer error than "unknown key"
  for (const std::string& n : normal_law_names()) {
    if (n == name) continue;
    const NormalLawParams other = default_law_params(n, path);
    std::visit([&](const auto& p) { p.for_each_parameter(p, ParameterKeys{others}); }, other);
  }
  std::vector<std::string> allowed = keys;
  for (const std::string& k : others)
    if (std::find(keys.begin(), keys.end(), k) == keys.end() && contact.is_object() && contact.contains(k)) {
      std::string list;  // the law's own keys (after "normal" and "rolling")
      for (std::size_t i = 2; i < keys.size(); ++i) list += (list.empty() ? "" : ", ") + keys[i];
      r.error(path + "/" + k, "the " + name + " law has no parameter " + k +
                                  (list.empty() ? "; it has no parameters" : "; its parameters are " + list));
      allowed.push_back(k);
    }
  r.object(contact, path, allowed);
  std::visit([&](auto& p) { p.for_each_parameter(p, ParameterReader{r, contact, path}); }, s.law);
  s.rolling = r.boolean(contact, path, "rolling", false);
  if (errors.size() == before) {  // the law's own checks (ranges, parameters that go together)
    try {
      validate_law_params(s.law, path);
    } catch (const InputError& e) {
      errors.push_back(e.what());
    }
  }
}

Stage read_stage(Reader& r, const json& v, const std::string& path, std::vector<std::string>& errors) {
  const std::size_t before = errors.size();
  const std::string type = r.choice(v, path, "type", "isotropic", {"isotropic", "oedometer", "triaxial", "stiffness"});
  if (errors.size() > before) return IsotropicStage{};
  if (type == "stiffness") {
    r.object(v, path, {"type", "pressures", "amplitude", "unbalanced", "local_damping", "max_steps", "sliding"});
    StiffnessStage s;
    StiffnessSpec& o = s.spec;
    const bool has = v.is_object() && v.contains("pressures");
    const json& ps = has ? v.at("pressures") : json();
    bool ok = has && ps.is_array() && ps.size() >= 2;
    for (std::size_t i = 0; ok && i < ps.size(); ++i)
      ok = ps[i].is_number() && std::isfinite(ps[i].get<double>()) && ps[i].get<double>() > 0.0 &&
           (i == 0 || ps[i].get<double>() > ps[i - 1].get<double>());
    if (!ok)
      r.error(path + "/pressures",
              "must be at least 2 pressures > 0 Pa, strictly ascending, e.g. [5e4, 1e5, 2e5] (got " +
                  (has ? show(ps) : std::string("nothing")) + ")");
    else
      for (const json& x : ps) o.pressures.push_back(x.get<double>());
    o.amplitude = r.number(
        v, path, "amplitude", o.amplitude, [](double x) { return x > 0.0 && x <= 1e-3; },
        "must be in (0, 1e-3]: a small-strain probe");
    o.unbalanced = r.number(v, path, "unbalanced", o.unbalanced, positive, "must be > 0");
    o.local_damping = r.number(
        v, path, "local_damping", o.local_damping, [](double x) { return x >= 0.0 && x < 1.0; }, "must be in [0, 1)");
    o.max_steps = static_cast<std::uint64_t>(
        r.integer(v, path, "max_steps", static_cast<std::int64_t>(o.max_steps), 1, 1'000'000'000'000LL));
    o.consolidation.max_steps = o.max_steps;
    o.sliding = r.boolean(v, path, "sliding", o.sliding);
    return s;
  }
  if (type == "isotropic") {
    r.object(v, path,
             {"type", "pressure", "tolerance", "unbalanced", "max_steps", "max_wall_speed", "max_inertial_number",
              "relaxation", "local_damping", "friction"});
    IsotropicStage s;
    IsotropicSpec& o = s.spec;
    o.pressure = r.number(v, path, "pressure", o.pressure, positive, "must be > 0 Pa");
    o.tolerance = r.number(
        v, path, "tolerance", o.tolerance, [](double x) { return x > 0.0 && x < 1.0; }, "must be in (0, 1)");
    o.unbalanced = r.number(v, path, "unbalanced", o.unbalanced, positive, "must be > 0");
    o.max_steps = static_cast<std::uint64_t>(
        r.integer(v, path, "max_steps", static_cast<std::int64_t>(o.max_steps), 1, 1'000'000'000'000LL));
    o.max_wall_speed =
        r.number(v, path, "max_wall_speed", o.max_wall_speed, non_negative, "must be >= 0 m/s (0 = automatic)");
    o.max_inertial_number = r.number(v, path, "max_inertial_number", o.max_inertial_number, positive,
                                     "must be > 0 (the cap on I = edot d sqrt(rho / p) while the cell compresses)");
    o.relaxation = r.number(
        v, path, "relaxation", o.relaxation, [](double x) { return x > 0.0 && x <= 1.0; }, "must be in (0, 1]");
    o.local_damping = r.number(
        v, path, "local_damping", o.local_damping, [](double x) { return x >= 0.0 && x < 1.0; }, "must be in [0, 1)");
    o.friction = r.number(
        v, path, "friction", o.friction, [](double x) { return x >= 0.0 || x == -1.0; },
        "must be >= 0 (or -1: the material's)");
    return s;
  }
  r.object(v, path,
           {"type", "final_strain", "final_axial_stress", "record_every", "axial_strain_rate", "confining",
            "max_inertial_number", "local_damping", "relaxation"});
  LoadingSpec o;
  if (v.is_object() && v.contains("final_strain") && v.contains("final_axial_stress"))
    r.error(path + "/final_axial_stress", "give final_strain or final_axial_stress, not both: a leg ends at one");
  o.final_strain = r.number(
      v, path, "final_strain", o.final_strain, [](double x) { return x > -1.0 && x < 1.0; },
      "must be in (-1, 1): the axial strain since the first loading stage, compression +");
  if (v.is_object() && v.contains("final_axial_stress"))
    o.final_axial_stress =
        r.number(v, path, "final_axial_stress", 0.0, non_negative, "must be >= 0 Pa (compression +)");
  o.record_every = r.number(v, path, "record_every", o.record_every, positive, "must be > 0");
  o.axial_strain_rate = r.number(v, path, "axial_strain_rate", o.axial_strain_rate, non_negative,
                                 "must be >= 0 1/s (0 = from max_inertial_number)");
  o.confining = r.number(v, path, "confining", o.confining, positive, "must be > 0 Pa");
  o.max_inertial_number = r.number(v, path, "max_inertial_number", o.max_inertial_number, positive, "must be > 0");
  o.local_damping = r.number(
      v, path, "local_damping", o.local_damping, [](double x) { return x >= 0.0 && x < 1.0; }, "must be in [0, 1)");
  o.relaxation = r.number(
      v, path, "relaxation", o.relaxation, [](double x) { return x > 0.0 && x <= 1.0; }, "must be in (0, 1]");

  if (type == "oedometer") return OedometerStage{o};
  return TriaxialStage{o};
}

std::string cell_name(CellKind c) {
  switch (c) {
    case CellKind::walls:
      return "walls";
    case CellKind::periodic_lateral:
      return "periodic-lateral";
    case CellKind::periodic:
      break;
  }
  return "periodic";
}
std::string distribution_name(SizeDistribution d) {
  switch (d) {
    case SizeDistribution::gaussian:
      return "gaussian";
    case SizeDistribution::lognormal:
      return "lognormal";
    case SizeDistribution::uniform:
      return "uniform";
    case SizeDistribution::table:
      return "table";
  }
  return "gaussian";
}

json contact_json(const StudySpec& s) {
  json out = {{"normal", std::string(law_name(s.law))}, {"rolling", s.rolling}};
  std::visit([&](const auto& p) { p.for_each_parameter(p, ParameterWriter{out}); }, s.law);
  return out;
}

json material_json(const Material& m) {
  return {{"density", m.density},   {"youngs_modulus", m.youngs_modulus}, {"poisson_ratio", m.poisson_ratio},
          {"friction", m.friction}, {"restitution", m.restitution},       {"rolling_friction", m.rolling_friction}};
}

}  // namespace

StudySpec parse_study(const json& doc, std::vector<std::string>& errors) {
  Reader r(errors);
  StudySpec s;
  if (!r.object(
          doc, "",
          {"name", "notes", "seed", "realisations", "database", "paired", "material", "wall_material", "particles",
           "roughness", "contact", "specimen", "stages", "simulation", "sweep", "vtk", "stopping", "links"}))
    return s;
  s.name = r.text(doc, "", "name", s.name);
  s.notes = r.text(doc, "", "notes", s.notes);
  s.seed = static_cast<std::uint64_t>(r.integer(doc, "", "seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
  s.realisations = static_cast<int>(r.integer(doc, "", "realisations", 1, 1, 100000));
  s.database = r.text(doc, "", "database", s.name + ".db");
  s.paired = r.boolean(doc, "", "paired", true);

  s.material = read_material(r, r.child(doc, "material"), "/material", Material{});
  Material wall = s.material;
  wall.friction = 0.0;
  s.wall_material = read_material(r, r.child(doc, "wall_material"), "/wall_material", wall);

  const json& particles = r.child(doc, "particles");
  r.object(particles, "/particles", {"count", "radius"});
  s.count = static_cast<std::size_t>(r.integer(particles, "/particles", "count", 1000, 1, 100'000'000));
  const json& radius = r.child(particles, "radius");
  const std::string rp = "/particles/radius";
  r.object(radius, rp, {"distribution", "mean", "relative_sd", "truncation_sds", "min", "max", "table"});
  const std::string dist =
      r.choice(radius, rp, "distribution", "gaussian", {"gaussian", "lognormal", "uniform", "table"});
  SizeSpec& z = s.radius;
  z.kind = dist == "lognormal" ? SizeDistribution::lognormal
           : dist == "uniform" ? SizeDistribution::uniform
           : dist == "table"   ? SizeDistribution::table
                               : SizeDistribution::gaussian;
  z.mean = r.number(radius, rp, "mean", z.mean, positive, "must be > 0 m");
  z.relative_sd = r.number(
      radius, rp, "relative_sd", z.relative_sd,
      [&](double x) { return x >= 0.0 && (z.kind != SizeDistribution::gaussian || x < 1.0); },
      z.kind == SizeDistribution::gaussian ? "must be in [0, 1)" : "must be >= 0");
  z.truncation_sds = r.number(radius, rp, "truncation_sds", z.truncation_sds, positive, "must be > 0");
  z.min = r.number(radius, rp, "min", z.min, non_negative, "must be >= 0 m");
  z.max = r.number(radius, rp, "max", z.max, non_negative, "must be >= 0 m");
  if (radius.is_object() && radius.contains("table")) {
    const json& t = radius.at("table");
    if (!t.is_array() || t.empty())
      r.error(rp + "/table", "must be a non-empty array of {\"radius\": m, \"fraction\": -}");
    else
      for (std::size_t i = 0; i < t.size(); ++i) {
        const std::string tp = rp + "/table/" + std::to_string(i);
        r.object(t[i], tp, {"radius", "fraction"});
        z.table_radius.push_back(r.number(t[i], tp, "radius", 0.0, positive, "must be > 0 m"));
        z.table_fraction.push_back(r.number(t[i], tp, "fraction", 0.0, non_negative, "must be >= 0"));
      }
  }
  try {
    validate(z, rp);
  } catch (const InputError& e) {
    errors.push_back(e.what());
  }

  const json& rough = r.child(doc, "roughness");
  r.object(rough, "/roughness", {"relative", "cv"});
  s.roughness.relative = r.number(rough, "/roughness", "relative", 0.0, non_negative, "must be >= 0 (sigma_i / R_i)");
  s.roughness.cv = r.number(rough, "/roughness", "cv", 0.0, non_negative, "must be >= 0");

  read_contact(r, r.child(doc, "contact"), s, errors);

  const json& specimen = r.child(doc, "specimen");
  r.object(specimen, "/specimen", {"cell", "aspect", "solid_fraction"});
  const std::string cell =
      r.choice(specimen, "/specimen", "cell", "periodic-lateral", {"walls", "periodic-lateral", "periodic"});
  s.cell = cell == "walls" ? CellKind::walls : cell == "periodic" ? CellKind::periodic : CellKind::periodic_lateral;
  s.solid_fraction = r.number(
      specimen, "/specimen", "solid_fraction", s.solid_fraction, [](double x) { return x > 0.0 && x <= 0.45; },
      "must be in (0, 0.45]: random placement jams near 0.38; the isotropic stage densifies");
  if (specimen.is_object() && specimen.contains("aspect")) {
    const json& a = specimen.at("aspect");
    if (!a.is_array() || a.size() != 3 ||
        !std::all_of(a.begin(), a.end(), [](const json& x) { return x.is_number() && x.get<double>() > 0.0; }))
      r.error("/specimen/aspect", "must be three positive numbers [x, y, z] (got " + show(a) + ")");
    else
      s.aspect = Vec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  }

  if (doc.contains("stages")) {
    const json& st = doc.at("stages");
    if (!st.is_array() || st.empty())
      r.error("/stages", "must be a non-empty array of stages");
    else
      for (std::size_t i = 0; i < st.size(); ++i)
        s.stages.push_back(read_stage(r, st[i], "/stages/" + std::to_string(i), errors));
  } else {
    r.error("/stages",
            "missing: give at least an isotropic stage, e.g. [{\"type\": \"isotropic\", \"pressure\": 5e5}]");
  }
  if (!s.stages.empty() && !std::holds_alternative<IsotropicStage>(s.stages.front()))
    r.error("/stages/0/type", "the first stage must be \"isotropic\" (it brings the specimen to equilibrium)");
  // The cumulative axial strain at the end of the previous loading leg; unknown after a leg that
  // ends at a stress.
  double reached = 0.0;
  bool known = true;
  for (std::size_t i = 0; i < s.stages.size(); ++i) {
    const std::string p = "/stages/" + std::to_string(i);
    const json& raw = doc.at("stages")[i];
    const bool typed =
        raw.is_object() && (!raw.contains("type") || (raw.at("type").is_string() &&
                                                      (raw.at("type") == "isotropic" || raw.at("type") == "oedometer" ||
                                                       raw.at("type") == "triaxial" || raw.at("type") == "stiffness")));
    if (!typed) continue;  // reported by read_stage
    if (i > 0 && std::holds_alternative<IsotropicStage>(s.stages[i]))
      r.error(p + "/type", "only the first stage may be \"isotropic\"");
    if (std::holds_alternative<StiffnessStage>(s.stages[i]) && s.cell != CellKind::periodic)
      r.error(p + "/type", "stiffness needs /specimen/cell \"periodic\" (the probes strain the periodic cell)");
    if (std::holds_alternative<IsotropicStage>(s.stages[i]) || std::holds_alternative<StiffnessStage>(s.stages[i]))
      continue;
    const LoadingSpec& o = std::holds_alternative<OedometerStage>(s.stages[i])
                               ? std::get<OedometerStage>(s.stages[i]).spec
                               : std::get<TriaxialStage>(s.stages[i]).spec;
    if (o.final_axial_stress) {
      known = false;
      continue;
    }
    if (known) {
      const double range = std::abs(o.final_strain - reached);
      if (!(range > 0.0))
        r.error(p + "/final_strain", "equals " + to_text(reached) +
                                         ", where the loading leg before it ends: final_strain is the axial strain "
                                         "since the start of the first loading stage, cumulative (below it unloads)");
      else if (o.record_every > range)
        r.error(p + "/record_every", "must not exceed the stage's strain range, |final_strain - " + to_text(reached) +
                                         "| = " + to_text(range));
      else if (range / o.record_every > kMaxRecordsPerStage)
        r.error(p + "/record_every", "gives " + to_text(range / o.record_every) + " records in the stage; at most " +
                                         to_text(kMaxRecordsPerStage) + ": record less often (e.g. " +
                                         to_text(range / 1000.0) + ")");
    }
    reached = o.final_strain;
    known = true;
  }

  const json& sim = r.child(doc, "simulation");
  r.object(sim, "/simulation", {"time_step_safety", "skin", "threads", "max_overlap"});
  s.max_overlap = r.number(
      sim, "/simulation", "max_overlap", s.max_overlap, [](double x) { return x > 0.0 && x <= 1.0; },
      "must be in (0, 1], a fraction of the smaller radius");
  s.time_step_safety = r.number(
      sim, "/simulation", "time_step_safety", s.time_step_safety, [](double x) { return x > 0.0 && x <= 1.0; },
      "must be in (0, 1]");
  s.skin = r.number(sim, "/simulation", "skin", s.skin, non_negative, "must be >= 0 m (0 = r_min / 4)");
  s.threads = static_cast<int>(r.integer(sim, "/simulation", "threads", 1, 1, 1024));

  const json& vtk = r.child(doc, "vtk");
  r.object(vtk, "/vtk", {"directory", "strains"});
  s.vtk_directory = r.text(vtk, "/vtk", "directory", s.vtk_directory);
  if (vtk.is_object() && vtk.contains("strains")) {
    const json& st = vtk.at("strains");
    if (!st.is_array() ||
        !std::all_of(st.begin(), st.end(), [](const json& x) { return x.is_number() && x.get<double>() >= 0.0; }))
      r.error("/vtk/strains", "must be an array of axial strains >= 0 (got " + show(st) + ")");
    else
      for (const json& x : st) s.vtk_strains.push_back(x.get<double>());
  }

  if (doc.contains("stopping")) {
    const json& st = doc.at("stopping");
    const std::string p = "/stopping";
    if (r.object(st, p, {"quantity", "kind", "half_width", "relative_half_width", "level", "max_realisations"})) {
      StoppingRule rule;
      rule.quantity = r.text(st, p, "quantity", "");
      if (rule.quantity.empty())
        r.error(p + "/quantity", "missing: a scalar (e.g. porosity_initial) or a recorded quantity (e.g. porosity)");
      else if (!find_record_quantity(rule.quantity) && !find_scalar_quantity(rule.quantity))
        r.error(p + "/quantity", "unknown quantity \"" + rule.quantity + "\"; use one of " + quantity_list());
      rule.kind = r.choice(st, p, "kind", rule.kind, {"mean", "simultaneous"});
      const bool absolute = st.contains("half_width"), relative = st.contains("relative_half_width");
      if (absolute == relative)
        r.error(p,
                "give exactly one of half_width (in the quantity's unit) and relative_half_width (a fraction of the "
                "largest |mean|)");
      rule.half_width = r.number(st, p, "half_width", 0.0, positive, "must be > 0 (the quantity's unit)");
      rule.relative_half_width = r.number(
          st, p, "relative_half_width", 0.0, [](double x) { return x > 0.0 && x < 1.0; }, "must be in (0, 1)");
      rule.level = r.number(
          st, p, "level", rule.level, [](double x) { return x > 0.0 && x < 1.0; }, "must be in (0, 1)");
      rule.max_realisations = static_cast<int>(r.integer(st, p, "max_realisations", rule.max_realisations, 2, 100000));
      if (s.realisations < 2)
        r.error("/realisations",
                "with a stopping rule this is the minimum number of realisations per case: must be >= 2 "
                "(got " +
                    std::to_string(s.realisations) + ")");
      else if (rule.max_realisations < s.realisations)
        r.error(p + "/max_realisations",
                "must be >= /realisations, the minimum (" + std::to_string(s.realisations) + ")");
      s.stopping = rule;
    }
  }

  if (doc.contains("links")) {
    const json& links = doc.at("links");
    if (!links.is_object())
      r.error("/links", "must be an object {\"/target/pointer\": \"/source/pointer\", ...}");
    else
      for (const auto& [target, source] : links.items()) {
        const std::string where = "/links/" + escape_pointer_token(target);
        if (!source.is_string()) {
          r.error(where, "must be a JSON pointer into the study (a string), e.g. \"/material/youngs_modulus\"");
          continue;
        }
        bool valid = true;
        for (const std::string& p : {target, source.get<std::string>()}) {
          try {
            if (p.empty() || p[0] != '/') throw std::invalid_argument(p);
            (void)json::json_pointer(p);
          } catch (const std::exception&) {
            r.error(where, "\"" + p + "\" is not a JSON pointer into the study (RFC 6901: \"/a/b\")");
            valid = false;
          }
        }
        if (!valid) continue;
        if (const std::string why = unsweepable(target); !why.empty()) {
          r.error(where, "\"" + target + "\" cannot vary between cases: " + why);
          continue;
        }
        s.links.emplace_back(target, source.get<std::string>());
      }
  }

  if (doc.contains("sweep")) {
    const json& sw = doc.at("sweep");
    if (!sw.is_object())
      r.error("/sweep", "must be an object {\"/json/pointer\": [values, ...]}");
    else
      for (const auto& [key, values] : sw.items()) {
        if (key.empty() || key[0] != '/') {
          r.error("/sweep", "\"" + key + "\" must be a JSON pointer into the study, e.g. \"/roughness/relative\"");
          continue;
        }
        try {
          (void)json::json_pointer(key);
        } catch (const json::exception&) {
          r.error("/sweep",
                  "\"" + key + "\" is not a valid JSON pointer (RFC 6901: \"/a/b\", with ~0 for ~ and ~1 for /)");
          continue;
        }
        if (const std::string why = unsweepable(key); !why.empty()) {
          r.error("/sweep/" + escape_pointer_token(key), "\"" + key + "\" cannot vary between cases: " + why);
          continue;
        }
        if (!values.is_array() || values.empty()) {
          r.error("/sweep", "\"" + key + "\" must map to a non-empty array of values");
          continue;
        }
        s.sweep.push_back({key, std::vector<json>(values.begin(), values.end())});
      }
    // The case count, checked before anything is expanded (a product can overflow any integer).
    std::int64_t count = 1;
    std::string factors;
    for (const SweepParameter& p : s.sweep) {
      factors += (factors.empty() ? "" : " x ") + std::to_string(p.values.size());
      count = count > kMaxCases
                  ? count
                  : count * static_cast<std::int64_t>(std::min<std::size_t>(p.values.size(), kMaxCases + 1));
    }
    if (count > kMaxCases)
      r.error("/sweep", factors + " values make more than " + std::to_string(kMaxCases) +
                            " cases, the most one study holds: split it into several studies");
    else {
      const std::int64_t per_case = s.stopping ? s.stopping->max_realisations : s.realisations;
      if (count * per_case > kMaxRealisationsTotal)
        r.error(s.stopping ? "/stopping/max_realisations" : "/realisations",
                std::to_string(count) + " case(s) x " + std::to_string(per_case) +
                    " realisations = " + std::to_string(count * per_case) + "; at most " +
                    std::to_string(kMaxRealisationsTotal) + " realisations in one study");
    }
  }
  return s;
}

json to_json(const StudySpec& s) {
  json stages = json::array();
  for (const Stage& st : s.stages) {
    if (const auto* iso = std::get_if<IsotropicStage>(&st)) {
      const IsotropicSpec& o = iso->spec;
      stages.push_back({{"type", "isotropic"},
                        {"pressure", o.pressure},
                        {"tolerance", o.tolerance},
                        {"unbalanced", o.unbalanced},
                        {"max_steps", o.max_steps},
                        {"max_wall_speed", o.max_wall_speed},
                        {"max_inertial_number", o.max_inertial_number},
                        {"relaxation", o.relaxation},
                        {"local_damping", o.local_damping},
                        {"friction", o.friction}});
    } else if (const auto* stiff = std::get_if<StiffnessStage>(&st)) {
      const StiffnessSpec& o = stiff->spec;
      stages.push_back({{"type", "stiffness"},
                        {"pressures", o.pressures},
                        {"amplitude", o.amplitude},
                        {"unbalanced", o.unbalanced},
                        {"local_damping", o.local_damping},
                        {"max_steps", o.max_steps},
                        {"sliding", o.sliding}});
    } else {
      const bool oed = std::holds_alternative<OedometerStage>(st);
      const LoadingSpec& o = oed ? std::get<OedometerStage>(st).spec : std::get<TriaxialStage>(st).spec;
      json leg = {{"type", oed ? "oedometer" : "triaxial"},
                  {"record_every", o.record_every},
                  {"axial_strain_rate", o.axial_strain_rate},
                  {"confining", o.confining},
                  {"max_inertial_number", o.max_inertial_number},
                  {"local_damping", o.local_damping},
                  {"relaxation", o.relaxation}};
      if (o.final_axial_stress)
        leg["final_axial_stress"] = *o.final_axial_stress;
      else
        leg["final_strain"] = o.final_strain;
      stages.push_back(leg);
    }
  }
  json radius = {{"distribution", distribution_name(s.radius.kind)},
                 {"mean", s.radius.mean},
                 {"relative_sd", s.radius.relative_sd},
                 {"truncation_sds", s.radius.truncation_sds},
                 {"min", s.radius.min},
                 {"max", s.radius.max}};
  if (s.radius.kind == SizeDistribution::table) {
    radius["table"] = json::array();
    for (std::size_t i = 0; i < s.radius.table_radius.size(); ++i)
      radius["table"].push_back({{"radius", s.radius.table_radius[i]}, {"fraction", s.radius.table_fraction[i]}});
  }
  json sweep = json::object();
  for (const SweepParameter& p : s.sweep) sweep[p.path] = p.values;
  json out = {{"name", s.name},
              {"notes", s.notes},
              {"seed", s.seed},
              {"realisations", s.realisations},
              {"database", s.database},
              {"paired", s.paired},
              {"material", material_json(s.material)},
              {"wall_material", material_json(s.wall_material)},
              {"particles", {{"count", s.count}, {"radius", radius}}},
              {"roughness", {{"relative", s.roughness.relative}, {"cv", s.roughness.cv}}},
              {"contact", contact_json(s)},
              {"specimen",
               {{"cell", cell_name(s.cell)},
                {"aspect", {s.aspect.x(), s.aspect.y(), s.aspect.z()}},
                {"solid_fraction", s.solid_fraction}}},
              {"stages", stages},
              {"simulation",
               {{"time_step_safety", s.time_step_safety},
                {"skin", s.skin},
                {"threads", s.threads},
                {"max_overlap", s.max_overlap}}},
              {"sweep", sweep},
              {"vtk", {{"directory", s.vtk_directory}, {"strains", s.vtk_strains}}}};
  // Written only when present: the normalised form of a study without one is unchanged.
  if (s.stopping) {
    const StoppingRule& r = *s.stopping;
    json st = {
        {"quantity", r.quantity}, {"kind", r.kind}, {"level", r.level}, {"max_realisations", r.max_realisations}};
    if (r.half_width > 0.0)
      st["half_width"] = r.half_width;
    else
      st["relative_half_width"] = r.relative_half_width;
    out["stopping"] = st;
  }
  if (!s.links.empty()) {  // written only when present, like "stopping"
    json links = json::object();
    for (const auto& [target, source] : s.links) links[target] = source;
    out["links"] = links;
  }
  return out;
}

std::string upgrade_stored_study(const std::string& text) {
  json doc = json::parse(text);
  const std::vector<std::string> moved = {"mu", "asperity_density", "asperity_radius"};
  if (!doc.is_object() || !doc.contains("material") || !doc["material"].is_object() || !doc["material"].contains("mu"))
    return text;  // today's form
  json& contact = doc["contact"];
  const bool rough = contact.value("normal", std::string()) == "rough-gw";
  for (const std::string& key : moved) {
    if (rough && doc["material"].contains(key)) contact[key] = doc["material"][key];
    for (const char* m : {"material", "wall_material"})
      if (doc.contains(m) && doc[m].is_object()) doc[m].erase(key);
  }
  if (!rough) contact.erase("coefficients");
  return doc.dump();
}

namespace {

// One InputError with every message, a line each (sorted and without repeats with `sort`).
void throw_if_any(std::vector<std::string> errors, bool sort) {
  if (errors.empty()) return;
  if (sort) {
    std::sort(errors.begin(), errors.end());
    errors.erase(std::unique(errors.begin(), errors.end()), errors.end());
  }
  std::string all;
  for (const std::string& e : errors) all += (all.empty() ? "" : "\n") + e;
  throw InputError(all);
}

// The links checked against the normalised study (both keys exist, same JSON type, the target is
// not swept, no cycle) and put in the order that applies a source before anything linked to it.
std::vector<std::pair<std::string, std::string>> ordered_links(const StudySpec& spec, const json& base) {
  std::vector<std::string> errors;
  std::map<std::string, std::string> source_of;
  for (const auto& [target, source] : spec.links) {
    const std::string where = "/links/" + escape_pointer_token(target);
    const json::json_pointer t(target), s(source);
    bool ok = true;
    for (const auto& [p, role] : {std::pair{t, "target"}, std::pair{s, "source"}})
      if (!base.contains(p)) {
        errors.push_back(where + ": the " + std::string(role) + " \"" + p.to_string() +
                         "\" names no key of the study (see docs/STUDY.md for the keys)");
        ok = false;
      }
    if (!ok) continue;
    if (target == source || target.rfind(source + "/", 0) == 0 || source.rfind(target + "/", 0) == 0) {
      errors.push_back(where + ": links a key to itself or to a part of itself (\"" + source + "\")");
      continue;
    }
    if (base.at(t).type() != base.at(s).type()) {
      errors.push_back(where + ": \"" + target + "\" is a " + base.at(t).type_name() + ", \"" + source + "\" a " +
                       base.at(s).type_name() + "; link keys of the same kind");
      continue;
    }
    for (const SweepParameter& p : spec.sweep)
      if (p.path == target || p.path.rfind(target + "/", 0) == 0 || target.rfind(p.path + "/", 0) == 0)
        errors.push_back(where + ": \"" + target + "\" is swept (\"" + p.path +
                         "\") and linked; a key takes its values from one of the two");
    source_of[target] = source;
  }
  // Depth-first from each target along its sources: a cycle returns to a target on the path.
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::string, int> state;  // 1 on the path, 2 done
  std::function<void(const std::string&, std::vector<std::string>&)> visit = [&](const std::string& target,
                                                                                 std::vector<std::string>& path) {
    if (state[target] == 2) return;
    if (state[target] == 1) {
      std::string cycle;
      for (auto it = std::find(path.begin(), path.end(), target); it != path.end(); ++it) cycle += *it + " <- ";
      errors.push_back("/links: a cycle, " + cycle + target + "; a key cannot take its value from itself");
      return;
    }
    state[target] = 1;
    path.push_back(target);
    if (const auto it = source_of.find(source_of.at(target)); it != source_of.end()) visit(it->first, path);
    path.pop_back();
    state[target] = 2;
    order.emplace_back(target, source_of.at(target));
  };
  for (const auto& [target, source] : source_of) {
    std::vector<std::string> path;
    visit(target, path);
  }
  throw_if_any(std::move(errors), true);
  return order;
}

}  // namespace

std::vector<StudyCase> expand_cases(const StudySpec& spec) {
  json base = to_json(spec);
  base["sweep"] = json::object();
  base.erase("links");
  const auto links = ordered_links(spec, base);
  std::size_t total = 1;
  for (const SweepParameter& p : spec.sweep) {
    if (p.values.empty() || total > static_cast<std::size_t>(kMaxCases) / p.values.size())
      throw InputError("/sweep: more than " + std::to_string(kMaxCases) + " cases (or a parameter without values)");
    total *= p.values.size();
  }
  std::vector<StudyCase> cases;
  std::vector<std::string> errors;
  for (std::size_t c = 0; c < total; ++c) {
    json doc = base;
    StudyCase sc;
    sc.index = static_cast<int>(c);
    std::size_t rest = c;
    for (std::size_t i = spec.sweep.size(); i-- > 0;) {
      const SweepParameter& p = spec.sweep[i];
      const json& value = p.values[rest % p.values.size()];
      rest /= p.values.size();
      const json::json_pointer ptr(p.path);
      if (!base.contains(ptr)) {
        errors.push_back("/sweep: \"" + p.path + "\" names no key of the study (see docs/STUDY.md for the keys)");
        continue;
      }
      doc[ptr] = value;
      sc.parameters[p.path] = value;
    }
    bool linked = true;
    for (const auto& [target, source] : links) {
      // A sweep of a parent (e.g. "/material" as a whole) may leave a case without the key.
      const json::json_pointer t(target), s(source);
      if (!doc.contains(s) || !doc.contains(t)) {
        errors.push_back("case " + std::to_string(c) + " " + sc.parameters.dump() + ": /links/" +
                         escape_pointer_token(target) + ": \"" + (doc.contains(s) ? target : source) +
                         "\" names no key in this case (the sweep replaced a part of the study that holds it)");
        linked = false;
        break;
      }
      doc[t] = doc[s];
    }
    if (!linked) {
      cases.push_back(std::move(sc));
      continue;
    }
    std::vector<std::string> case_errors;
    sc.spec = parse_study(doc, case_errors);
    for (const std::string& e : case_errors)
      errors.push_back("case " + std::to_string(c) + " " + sc.parameters.dump() + ": " + e);
    cases.push_back(std::move(sc));
  }
  throw_if_any(std::move(errors), true);
  return cases;
}

StudySpec read_study_file(const std::string& path, std::vector<StudyCase>* cases) {
  if (std::filesystem::is_directory(path)) throw InputError(path + ": is a directory, not a study file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the study file");
  std::string text;
  {
    std::ostringstream buffer;
    buffer << in.rdbuf();
    text = buffer.str();
  }
  return read_study_text(text, path, cases);
}

StudySpec read_study_text(const std::string& text, const std::string& source, std::vector<StudyCase>* cases) {
  if (text.size() > kMaxStudyBytes)
    throw InputError(source + ": " + std::to_string(text.size()) + " bytes; a study file is at most " +
                     std::to_string(kMaxStudyBytes) + " bytes");
  const json doc = parse_json_strict(text, source);
  std::vector<std::string> errors;
  StudySpec spec = parse_study(doc, errors);
  throw_if_any(std::move(errors), false);
  std::vector<StudyCase> expanded = expand_cases(spec);  // every case of the sweep must be valid too
  if (cases) *cases = std::move(expanded);
  return spec;
}

}  // namespace sdem
