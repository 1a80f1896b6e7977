// parse_study: a study document into a StudySpec, every problem collected with its JSON pointer.
// The keys and their bounds come from the key lists (ensemble/study/sections.hpp and the engine's
// specs); what is here is the reading of the keys whose value is a structure, and the checks
// across keys.
#include "ensemble/study/reader.hpp"

#include "engine/core/error.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/study/design_reader.hpp"
#include "ensemble/study/keys.hpp"
#include "ensemble/study/sections.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sdem {
namespace {

using nlohmann::json;

// An engine check's InputError ("FIELD: what") as an error at `path`/FIELD.
template <class F>
void engine_check(std::vector<std::string>& errors, const std::string& path, F&& check) {
  try {
    check();
  } catch (const InputError& e) {
    errors.push_back(path + "/" + e.what());
  }
}

Material read_material(KeyReader& r, const json& v, const std::string& path, Material m) {
  // The rough law's parameters were keys of the materials before they moved to "contact".
  const std::vector<std::string> moved = {"mu", "asperity_density", "asperity_radius"};
  std::vector<std::string> allowed = key_names<Material>();
  allowed.insert(allowed.end(), moved.begin(), moved.end());
  r.object(v, path, allowed);
  for (const std::string& key : moved)
    if (v.is_object() && v.contains(key))
      r.error(path + "/" + key,
              "the contact law's parameters are no longer material properties: write it as /contact/" + key +
                  " (one value for spheres and walls; docs/STUDY.md, \"contact\")");
  read_keys<Material>(r, v, path, m);
  return m;
}

void read_particles(KeyReader& r, const json& doc, StudySpec& s, std::vector<std::string>& errors) {
  const json& particles = r.child(doc, "particles");
  r.object(particles, "/particles", key_names<ParticleKeys>(s));
  read_keys<ParticleKeys>(r, particles, "/particles", s);
  const json& radius = r.child(particles, "radius");
  const std::string rp = "/particles/radius";
  SizeSpec& z = s.radius;
  r.object(radius, rp, key_names<RadiusKeys>(z));
  read_keys<RadiusKeys>(r, radius, rp, z);
  if (radius.is_object() && radius.contains("table")) {
    const json& t = radius.at("table");
    if (!t.is_array() || t.empty())
      r.error(rp + "/table", "must be a non-empty array of {\"radius\": m, \"fraction\": -}");
    else
      for (std::size_t i = 0; i < t.size(); ++i) {
        const std::string tp = rp + "/table/" + std::to_string(i);
        r.object(t[i], tp, {"radius", "fraction"});
        z.table_radius.push_back(r.number(t[i], tp, "radius", 0.0, Bound::above(0.0), "m"));
        z.table_fraction.push_back(r.number(t[i], tp, "fraction", 0.0, Bound::at_least(0.0), "-"));
      }
  }
  engine_check(errors, rp, [&] { validate(z); });  // what each distribution needs
}

// A law's parameter names (Params::for_each_parameter).
std::vector<std::string> law_keys(const NormalLawParams& law) {
  std::vector<std::string> keys;
  std::visit([&](const auto& p) { p.for_each_parameter(p, keys::Names{keys}); }, law);
  return keys;
}

// "contact": {"normal": law, "rolling": bool, and the law's own parameters}.
void read_contact(KeyReader& r, const json& contact, StudySpec& s, std::vector<std::string>& errors) {
  const std::string path = "/contact";
  const std::size_t before = errors.size();
  const std::vector<std::string>& names = normal_law_names();
  const auto fallback = static_cast<std::size_t>(std::find(names.begin(), names.end(), "rough-gw") - names.begin());
  const std::string name = names[r.choice(contact, path, "normal", fallback, names)];
  s.law = default_law_params(name, path + "/normal");
  if (contact.is_object())
    for (const auto& [key, value] : contact.items()) s.contact_written.push_back(key);
  std::vector<std::string> keys = key_names<ContactKeys>(s);
  const std::vector<std::string> own = law_keys(s.law);
  keys.insert(keys.end(), own.begin(), own.end());
  std::vector<std::string> allowed = keys;
  for (const std::string& n : names) {  // another law's keys: named in a clearer error than "unknown key"
    if (n == name) continue;
    for (const std::string& k : law_keys(default_law_params(n, path)))
      if (std::find(keys.begin(), keys.end(), k) == keys.end() && contact.is_object() && contact.contains(k) &&
          std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
        r.error(path + "/" + k,
                "the " + name + " law has no parameter " + k +
                    (own.empty() ? "; it has no parameters" : "; its parameters are " + join_names(own)));
        allowed.push_back(k);
      }
  }
  r.object(contact, path, allowed);
  std::visit([&](auto& p) { p.for_each_parameter(p, keys::Read{r, contact, path}); }, s.law);
  read_keys<ContactKeys>(r, contact, path, s);
  if (errors.size() == before) {  // the law's own checks (ranges, parameters that go together)
    try {
      validate_law_params(s.law, path);
    } catch (const InputError& e) {
      errors.push_back(e.what());
    }
  }
}

void read_specimen(KeyReader& r, const json& doc, StudySpec& s) {
  const json& specimen = r.child(doc, "specimen");
  r.object(specimen, "/specimen", key_names<SpecimenKeys>(s));
  read_keys<SpecimenKeys>(r, specimen, "/specimen", s);
  if (specimen.is_object() && specimen.contains("aspect")) {
    const json& a = specimen.at("aspect");
    if (!a.is_array() || a.size() != 3 ||
        !std::all_of(a.begin(), a.end(), [](const json& x) { return x.is_number() && x.get<double>() > 0.0; }))
      r.error("/specimen/aspect", "must be three positive numbers [x, y, z] (got " + show_json(a) + ")");
    else
      s.aspect = Vec3(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  }
}

Stage read_stage(KeyReader& r, const json& v, const std::string& path, std::vector<std::string>& errors) {
  const std::size_t before = errors.size();
  const std::vector<std::string> types(kStageTypes.begin(), kStageTypes.end());
  const std::string type = types[r.choice(v, path, "type", 0, types)];
  if (errors.size() > before) return IsotropicStage{};
  if (type == "stiffness") {
    StiffnessStage s;
    StiffnessSpec& o = s.spec;
    r.object(v, path, key_names<StiffnessStageKeys>(o));
    const bool has = v.is_object() && v.contains("pressures");
    const json& ps = has ? v.at("pressures") : json();
    bool ok = has && ps.is_array() && ps.size() >= 2;
    for (std::size_t i = 0; ok && i < ps.size(); ++i)
      ok = ps[i].is_number() && std::isfinite(ps[i].get<double>()) && ps[i].get<double>() > 0.0 &&
           (i == 0 || ps[i].get<double>() > ps[i - 1].get<double>());
    if (!ok)
      r.error(path + "/pressures",
              "must be at least 2 pressures > 0 Pa, strictly ascending, e.g. [5e4, 1e5, 2e5] (got " +
                  (has ? show_json(ps) : std::string("nothing")) + ")");
    else
      for (const json& x : ps) o.pressures.push_back(x.get<double>());
    read_keys<StiffnessStageKeys>(r, v, path, o);
    o.consolidation.max_steps = o.max_steps;
    return s;
  }
  if (type == "isotropic") {
    IsotropicStage s;
    r.object(v, path, key_names<IsotropicStageKeys>(s.spec));
    read_keys<IsotropicStageKeys>(r, v, path, s.spec);
    return s;
  }
  LoadingSpec o;
  r.object(v, path, key_names<LoadingStageKeys>(o));
  if (v.is_object() && v.contains("final_strain") && v.contains("final_axial_stress"))
    r.error(path + "/final_axial_stress", "give final_strain or final_axial_stress, not both: a leg ends at one");
  read_keys<LoadingStageKeys>(r, v, path, o);
  if (type == "oedometer") return OedometerStage{o};
  return TriaxialStage{o};
}

// The checks across stages: the first stage and only it isotropic, a stiffness stage in a periodic
// cell, each loading leg's strain range and its records.
void check_stage_sequence(KeyReader& r, const json& doc, const StudySpec& s) {
  double reached = 0.0;  // the cumulative axial strain where the previous leg ends ...
  bool known = true;     // ... unknown after a leg that ends at a stress
  for (std::size_t i = 0; i < s.stages.size(); ++i) {
    const std::string p = "/stages/" + std::to_string(i);
    const json& raw = doc.at("stages")[i];
    const bool typed = raw.is_object() &&
                       (!raw.contains("type") || (raw.at("type").is_string() &&
                                                  std::find(kStageTypes.begin(), kStageTypes.end(),
                                                            raw.at("type").get<std::string>()) != kStageTypes.end()));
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
}

void read_stages(KeyReader& r, const json& doc, StudySpec& s, std::vector<std::string>& errors) {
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
  check_stage_sequence(r, doc, s);
}

void read_vtk(KeyReader& r, const json& doc, StudySpec& s) {
  const json& vtk = r.child(doc, "vtk");
  r.object(vtk, "/vtk", key_names<VtkKeys>(s));
  read_keys<VtkKeys>(r, vtk, "/vtk", s);
  if (vtk.is_object() && vtk.contains("strains")) {
    const json& st = vtk.at("strains");
    if (!st.is_array() ||
        !std::all_of(st.begin(), st.end(), [](const json& x) { return x.is_number() && x.get<double>() >= 0.0; }))
      r.error("/vtk/strains", "must be an array of axial strains >= 0 (got " + show_json(st) + ")");
    else
      for (const json& x : st) s.vtk_strains.push_back(x.get<double>());
  }
}

void read_stopping(KeyReader& r, const json& doc, StudySpec& s) {
  if (!doc.contains("stopping")) return;
  const json& st = doc.at("stopping");
  const std::string p = "/stopping";
  StoppingRule rule;
  if (!r.object(st, p, key_names<StoppingKeys>(rule))) return;
  rule.quantity = r.text(st, p, "quantity", "");
  if (rule.quantity.empty())
    r.error(p + "/quantity", "missing: a scalar (e.g. porosity_initial) or a recorded quantity (e.g. porosity)");
  else if (!find_record_quantity(rule.quantity) && !find_scalar_quantity(rule.quantity))
    r.error(p + "/quantity", "unknown quantity \"" + rule.quantity + "\"; use one of " + quantity_list());
  const std::vector<std::string> kinds = {"mean", "simultaneous"};
  rule.kind = kinds[r.choice(st, p, "kind", rule.kind == "simultaneous" ? 1 : 0, kinds)];
  const bool absolute = st.contains("half_width"), relative = st.contains("relative_half_width");
  if (absolute == relative)
    r.error(p,
            "give exactly one of half_width (in the quantity's unit) and relative_half_width (a fraction of the "
            "largest |mean|)");
  read_keys<StoppingKeys>(r, st, p, rule);
  if (s.realisations < 2)
    r.error("/realisations",
            "with a stopping rule this is the minimum number of realisations per case: must be >= 2 (got " +
                std::to_string(s.realisations) + ")");
  else if (rule.max_realisations < s.realisations)
    r.error(p + "/max_realisations", "must be >= /realisations, the minimum (" + std::to_string(s.realisations) + ")");
  s.stopping = rule;
}

// A JSON pointer as written in a study: a string starting with '/', valid by RFC 6901.
// "replication": {"packings": P, "roughness_draws": R} sets realisations to P x R.
void read_replication(KeyReader& r, const json& doc, StudySpec& s) {
  if (!doc.contains("replication")) return;
  const json& rep = doc.at("replication");
  const std::string p = "/replication";
  if (!rep.is_object()) {
    r.error(p, "must be an object {\"packings\": P, \"roughness_draws\": R}");
    return;
  }
  Replication out;
  for (const auto& [key, value] : rep.items()) {
    if (key != "packings" && key != "roughness_draws") {
      r.error(p + "/" + escape_pointer_token(key), "unknown key; use packings and roughness_draws");
      continue;
    }
    if (!value.is_number_integer() || value.get<std::int64_t>() < 1 || value.get<std::int64_t>() > 100000) {
      r.error(p + "/" + key, "must be a whole number in [1, 100000]");
      continue;
    }
    (key == "packings" ? out.packings : out.roughness_draws) = value.get<int>();
  }
  if (!rep.contains("packings") || !rep.contains("roughness_draws"))
    r.error(p, "give both packings and roughness_draws");
  const std::int64_t n = static_cast<std::int64_t>(out.packings) * out.roughness_draws;
  if (n < 2 || n > 100000)
    r.error(p, "packings x roughness_draws must be in [2, 100000] (got " + std::to_string(n) + ")");
  if (doc.contains("realisations") && doc.at("realisations") != json(n))
    r.error("/realisations", "with /replication the realisations of a case are packings x roughness_draws (" +
                                 std::to_string(n) + "); leave realisations out, or give " + std::to_string(n));
  if (doc.contains("stopping"))
    r.error(p,
            "and /stopping do not combine: a stopping rule adds replicates one by one, a nested design adds "
            "whole packings; give one of the two");
  s.realisations = static_cast<int>(std::min<std::int64_t>(n, 100000));
  s.replication = out;
}

void read_links(KeyReader& r, const json& doc, StudySpec& s) {
  if (!doc.contains("links")) return;
  const json& links = doc.at("links");
  if (!links.is_object()) {
    r.error("/links", "must be an object {\"/target/pointer\": \"/source/pointer\", ...}");
    return;
  }
  for (const auto& [target, source] : links.items()) {
    const std::string where = "/links/" + escape_pointer_token(target);
    if (!source.is_string()) {
      r.error(where, "must be a JSON pointer into the study (a string), e.g. \"/material/youngs_modulus\"");
      continue;
    }
    bool valid = true;
    for (const std::string& p : {target, source.get<std::string>()})
      if (!valid_pointer(p)) {
        r.error(where, "\"" + p + "\" is not a JSON pointer into the study (RFC 6901: \"/a/b\")");
        valid = false;
      }
    if (!valid) continue;
    if (const std::string why = unsweepable(target); !why.empty()) {
      r.error(where, "\"" + target + "\" cannot vary between cases: " + why);
      continue;
    }
    s.links.emplace_back(target, source.get<std::string>());
  }
}

void read_sweep(KeyReader& r, const json& doc, StudySpec& s) {
  if (!doc.contains("sweep")) return;
  const json& sw = doc.at("sweep");
  if (!sw.is_object()) {
    r.error("/sweep", "must be an object {\"/json/pointer\": [values, ...]}");
  } else {
    for (const auto& [key, values] : sw.items()) {
      if (key.empty() || key[0] != '/') {
        r.error("/sweep", "\"" + key + "\" must be a JSON pointer into the study, e.g. \"/roughness/relative\"");
        continue;
      }
      if (!valid_pointer(key)) {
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
  if (count > kMaxCases) {
    r.error("/sweep", factors + " values make more than " + std::to_string(kMaxCases) +
                          " cases, the most one study holds: split it into several studies");
    return;
  }
  const std::int64_t per_case = s.stopping ? s.stopping->max_realisations : s.realisations;
  if (count * per_case > kMaxRealisationsTotal)
    r.error(s.stopping ? "/stopping/max_realisations" : "/realisations",
            std::to_string(count) + " case(s) x " + std::to_string(per_case) +
                " realisations = " + std::to_string(count * per_case) + "; at most " +
                std::to_string(kMaxRealisationsTotal) + " realisations in one study");
}

}  // namespace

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
      {"/labels", "the labels are the study's"},
      {"/design", "the design is the study's"},
      {"/replication", "the replication is the study's, like the number of realisations"},
  };
  for (const auto& [key, why] : fixed)
    if (pointer == key || pointer.rfind(key + "/", 0) == 0) return why;
  return {};
}

bool valid_pointer(const std::string& p) {
  if (p.empty() || p[0] != '/') return false;
  try {
    (void)json::json_pointer(p);
  } catch (const json::exception&) {
    return false;
  }
  return true;
}

std::string escape_pointer_token(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
  return out;
}

StudySpec parse_study(const json& doc, std::vector<std::string>& errors) {
  KeyReader r(errors);
  StudySpec s;
  if (!r.object(doc, "", key_names<TopLevelKeys>(s))) return s;
  read_keys<TopLevelKeys>(r, doc, "", s);
  if (!doc.contains("database")) s.database = s.name + ".db";

  s.material = read_material(r, r.child(doc, "material"), "/material", Material{});
  Material wall = s.material;
  wall.friction = 0.0;  // walls are frictionless unless the study says otherwise
  s.wall_material = read_material(r, r.child(doc, "wall_material"), "/wall_material", wall);

  read_particles(r, doc, s, errors);
  const json& rough = r.child(doc, "roughness");
  r.object(rough, "/roughness", key_names<RoughnessSpec>());
  read_keys<RoughnessSpec>(r, rough, "/roughness", s.roughness);
  read_contact(r, r.child(doc, "contact"), s, errors);
  read_specimen(r, doc, s);
  read_stages(r, doc, s, errors);

  const json& sim = r.child(doc, "simulation");
  r.object(sim, "/simulation", key_names<SimulationKeys>(s));
  read_keys<SimulationKeys>(r, sim, "/simulation", s);

  read_vtk(r, doc, s);
  read_stopping(r, doc, s);
  read_replication(r, doc, s);
  read_links(r, doc, s);
  read_sweep(r, doc, s);
  read_design(r, doc, s);
  read_labels(r, doc, s);
  return s;
}

}  // namespace sdem
