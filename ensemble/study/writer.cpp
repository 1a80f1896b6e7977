// The normalised study (to_json: every key, defaults filled in), the upgrade of a study stored in
// an earlier form, and the key tables of docs/STUDY.md: all from the key lists
// (ensemble/study/sections.hpp and the engine's specs).
#include "ensemble/study/reader.hpp"
#include "ensemble/study/sections.hpp"

#include <variant>

namespace sdem {
namespace {

using nlohmann::json;

json stage_json(const Stage& st) {
  json out = json::object();
  if (const auto* iso = std::get_if<IsotropicStage>(&st)) {
    write_keys<IsotropicStageKeys>(iso->spec, out);
    out["type"] = stage_type(st);
  } else if (const auto* stiff = std::get_if<StiffnessStage>(&st)) {
    write_keys<StiffnessStageKeys>(stiff->spec, out);
    out["type"] = stage_type(st);
    out["pressures"] = stiff->spec.pressures;
  } else {
    const bool oed = std::holds_alternative<OedometerStage>(st);
    const LoadingSpec& o = oed ? std::get<OedometerStage>(st).spec : std::get<TriaxialStage>(st).spec;
    write_keys<LoadingStageKeys>(o, out);
    out["type"] = stage_type(st);
    if (o.final_axial_stress) out.erase("final_strain");  // a leg ends at one of the two
  }
  return out;
}

json material_json(const Material& m) {
  json out = json::object();
  write_keys<Material>(m, out);
  return out;
}

}  // namespace

json to_json(const StudySpec& s) {
  json out = json::object();
  write_keys<TopLevelKeys>(s, out);
  out["material"] = material_json(s.material);
  out["wall_material"] = material_json(s.wall_material);

  json radius = json::object();
  write_keys<RadiusKeys>(s.radius, radius);
  if (s.radius.kind == SizeDistribution::table) {
    radius["table"] = json::array();
    for (std::size_t i = 0; i < s.radius.table_radius.size(); ++i)
      radius["table"].push_back({{"radius", s.radius.table_radius[i]}, {"fraction", s.radius.table_fraction[i]}});
  }
  json particles = json::object();
  write_keys<ParticleKeys>(s, particles);
  particles["radius"] = radius;
  out["particles"] = particles;

  json roughness = json::object();
  write_keys<RoughnessSpec>(s.roughness, roughness);
  out["roughness"] = roughness;

  json contact = json::object();
  write_keys<ContactKeys>(s, contact);
  contact["normal"] = std::string(law_name(s.law));
  std::visit([&](const auto& p) { p.for_each_parameter(p, keys::Write{contact}); }, s.law);
  out["contact"] = contact;

  json specimen = json::object();
  write_keys<SpecimenKeys>(s, specimen);
  specimen["aspect"] = {s.aspect.x(), s.aspect.y(), s.aspect.z()};
  out["specimen"] = specimen;

  json stages = json::array();
  for (const Stage& st : s.stages) stages.push_back(stage_json(st));
  out["stages"] = stages;

  json simulation = json::object();
  write_keys<SimulationKeys>(s, simulation);
  out["simulation"] = simulation;

  json sweep = json::object();
  for (const SweepParameter& p : s.sweep) sweep[p.path] = p.values;
  out["sweep"] = sweep;

  json vtk = json::object();
  write_keys<VtkKeys>(s, vtk);
  vtk["strains"] = s.vtk_strains;
  out["vtk"] = vtk;

  // Written only when present: the normalised form of a study without one is unchanged.
  if (s.stopping) {
    const StoppingRule& r = *s.stopping;
    json st = json::object();
    write_keys<StoppingKeys>(r, st);
    st["quantity"] = r.quantity;
    st["kind"] = r.kind;
    st.erase(r.half_width > 0.0 ? "relative_half_width" : "half_width");  // the one given
    out["stopping"] = st;
  }
  if (s.replication)  // written only when present, like "stopping"
    out["replication"] = {{"packings", s.replication->packings}, {"roughness_draws", s.replication->roughness_draws}};
  if (s.design) {  // written only when present, like "stopping"
    const Design& d = *s.design;
    json design = json::object();
    if (d.kind == Design::Kind::points) {
      design["points"] = d.table;
    } else {
      design["kind"] = design_kind_name(d.kind);
      design["points"] = d.points;
      json ranges = json::object();
      for (const DesignRange& r : d.ranges)
        ranges[r.path] = {{"range", {r.low, r.high}}, {"scale", r.log ? "log" : "linear"}};
      design["ranges"] = ranges;
      design["scramble"] = d.scramble;
    }
    out["design"] = design;
  }
  if (!s.labels.empty()) out["labels"] = s.labels;  // written only when present
  if (!s.links.empty()) {                           // written only when present, like "stopping"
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

std::vector<KeySection> study_key_sections() {
  const StudySpec s;
  std::vector<KeySection> out = {
      {"/", key_docs<TopLevelKeys>(s)},          {"/material", key_docs<Material>()},
      {"/particles", key_docs<ParticleKeys>(s)}, {"/particles/radius", key_docs<RadiusKeys>(s.radius)},
      {"/roughness", key_docs<RoughnessSpec>()}, {"/contact", key_docs<ContactKeys>(s)},
  };
  for (const std::string& name : normal_law_names()) {
    std::vector<KeyDoc> rows;
    std::visit([&](const auto& p) { p.for_each_parameter(p, keys::Docs{rows}); }, default_law_params(name, "law"));
    if (!rows.empty()) out.push_back({"/contact (" + name + ")", rows});
  }
  out.push_back({"/specimen", key_docs<SpecimenKeys>(s)});
  out.push_back({"/stages/N (isotropic)", key_docs<IsotropicStageKeys>(IsotropicSpec{})});
  out.push_back({"/stages/N (oedometer, triaxial)", key_docs<LoadingStageKeys>(LoadingSpec{})});
  out.push_back({"/stages/N (stiffness)", key_docs<StiffnessStageKeys>(StiffnessSpec{})});
  out.push_back({"/simulation", key_docs<SimulationKeys>(s)});
  out.push_back({"/vtk", key_docs<VtkKeys>(s)});
  out.push_back({"/stopping", key_docs<StoppingKeys>(StoppingRule{})});
  return out;
}

std::string key_table_markdown(const std::vector<KeyDoc>& rows) {
  std::string out = "| key | unit | default | range | meaning |\n|---|---|---|---|---|\n";
  for (const KeyDoc& k : rows) {
    std::string meaning = k.meaning;  // a | inside a cell would end it
    for (std::size_t at = meaning.find('|'); at != std::string::npos; at = meaning.find('|', at + 2))
      meaning.replace(at, 1, "\\|");
    out += "| `" + k.key + "` | " + (k.unit.empty() ? "" : k.unit) + " | " + k.default_value + " | " + k.range + " | " +
           meaning + " |\n";
  }
  return out;
}

}  // namespace sdem
