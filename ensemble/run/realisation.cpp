#include "ensemble/run/realisation.hpp"

#include "ensemble/io/text.hpp"
#include "ensemble/io/vtk.hpp"
#include "ensemble/run/random_stream.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <chrono>
#include <memory>

namespace sdem {

RealisationResult run_realisation(const StudySpec& spec, std::uint64_t seed, int case_index, int replicate,
                                  const RecordSink& on_record) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint32_t key_case = spec.paired ? 0u : static_cast<std::uint32_t>(case_index);
  auto stream = [&](StreamId id) {
    auto s = std::make_shared<RandomStream>(seed, key_case, static_cast<std::uint32_t>(replicate), id);
    return UniformSource([s] { return s->uniform(); });
  };
  SpecimenSpec sp;
  sp.count = spec.count;
  sp.sizes = spec.radius;
  sp.roughness = spec.roughness;
  sp.aspect = spec.aspect;
  sp.solid_fraction = spec.solid_fraction;
  const bool lateral = spec.cell != CellKind::walls;
  sp.periodic = {lateral, lateral, spec.cell == CellKind::periodic};
  sp.density = spec.material.density;
  Specimen specimen =
      generate_specimen(sp, stream(StreamId::sizes), stream(StreamId::positions), stream(StreamId::roughness));

  const ContactModel model = make_contact_model(spec.law, spec.rolling, "/contact");
  SimulationConfig config;
  config.time_step_safety = spec.time_step_safety;
  config.skin = spec.skin;
  config.threads = spec.threads;
  Laboratory lab(std::move(specimen), spec.cell, {spec.material, spec.wall_material}, 1, model, config);
  lab.set_max_overlap(spec.max_overlap);

  RealisationResult out;
  auto sink = [&](const LabRecord& r) {
    out.records.push_back(r);
    if (on_record) on_record(r);
    for (double e : spec.vtk_strains) {
      if (std::abs(e - r.nominal_strain) > 1e-9 || (e == 0.0 && r.stage != "isotropic")) continue;
      std::filesystem::create_directories(spec.vtk_directory);
      const std::string name = format_text("/case%d_rep%d_%s_%.4f.vtk", case_index, replicate, r.stage.c_str(), e);
      write_vtk(lab.simulation().particles(), spec.vtk_directory + name,
                spec.name + " case " + std::to_string(case_index) + " replicate " + std::to_string(replicate));
    }
  };
  for (const Stage& stage : spec.stages) {
    if (const auto* iso = std::get_if<IsotropicStage>(&stage))
      out.stages.push_back(lab.isotropic(iso->spec, sink));
    else if (const auto* oed = std::get_if<OedometerStage>(&stage))
      out.stages.push_back(lab.oedometer(oed->spec, sink));
    else if (const auto* stiff = std::get_if<StiffnessStage>(&stage))
      out.stages.push_back(lab.stiffness(stiff->spec, sink));
    else
      out.stages.push_back(lab.triaxial(std::get<TriaxialStage>(stage).spec, sink));
  }
  out.peak_overlap = lab.peak_overlap();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace sdem
