#include "ensemble/realisation/realisation.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/random_stream.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/io/vtk.hpp"
#include "ensemble/study/growth.hpp"
#include "ensemble/study/reader.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

namespace sdem {
namespace {

template <class T>
constexpr bool kIsVector = false;
template <class T, class A>
constexpr bool kIsVector<std::vector<T, A>> = true;

// One field of a record into or out of the archive: text, a vector, or plain data.
template <class Archive>
auto archive_field(Archive& a) {
  return [&a](auto& x) {
    using T = std::remove_const_t<std::remove_reference_t<decltype(x)>>;
    if constexpr (std::is_same_v<T, std::string>)
      a.text(x);
    else if constexpr (kIsVector<T>)
      a.vector(x);
    else
      a.value(x);
  };
}

// The records and stage summaries of a realisation so far (a checkpoint's second part).
void save_partial(ArchiveWriter& a, const RealisationResult& out) {
  a.value<std::uint64_t>(out.records.size());
  for (const LabRecord& r : out.records) LabRecord::for_each_field(r, archive_field(a));
  a.vector(out.stages);
  a.vector(out.stage_seconds);
}

void load_partial(ArchiveReader& a, RealisationResult& out) {
  out.records.resize(a.get<std::uint64_t>());
  for (LabRecord& r : out.records) LabRecord::for_each_field(r, archive_field(a));
  a.vector(out.stages);
  a.vector(out.stage_seconds);
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// A checkpoint is stamped with its case's identity, not the whole study's: growing the study
// (more realisations, edited notes) leaves it valid (study/growth.hpp).
std::optional<CheckpointSettings> stamped_settings(const CheckpointSettings* checkpoints, const StudySpec& spec) {
  if (!checkpoints) return std::nullopt;
  CheckpointSettings s = *checkpoints;
  s.study = case_identity(to_json(spec));
  return s;
}

// The specimen of replicate `replicate` of a case: its sizes, positions and roughness factors
// from their own streams.
Specimen realisation_specimen(const StudySpec& spec, std::uint64_t seed, int case_index, int replicate) {
  const std::uint32_t key_case = spec.paired ? 0u : static_cast<std::uint32_t>(case_index);
  // Nested replication: replicate r is packing r / R (sizes and positions keyed by it) with
  // roughness draw r mod R (the roughness factors' substream); without it, packing r, draw 0.
  const int draws = spec.replication ? spec.replication->roughness_draws : 1;
  const auto packing = static_cast<std::uint32_t>(replicate / draws);
  const auto draw = static_cast<std::uint64_t>(replicate % draws);
  auto stream = [&](StreamId id) {
    auto s = std::make_shared<RandomStream>(seed, key_case, packing, id, id == StreamId::roughness ? draw : 0);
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
  return generate_specimen(sp, stream(StreamId::sizes), stream(StreamId::positions), stream(StreamId::roughness));
}

}  // namespace

RealisationResult run_realisation(const StudySpec& spec, std::uint64_t seed, int case_index, int replicate,
                                  const RecordSink& on_record, const CheckpointSettings* checkpoints,
                                  const ThreadAllowance& threads) {
  const auto t0 = std::chrono::steady_clock::now();
  Specimen specimen = realisation_specimen(spec, seed, case_index, replicate);

  const ContactModel model = make_contact_model(spec.law, spec.rolling, "/contact");
  SimulationConfig config;
  config.time_step_safety = spec.time_step_safety;
  config.skin = spec.skin;
  config.threads = spec.threads;
  if (threads)
    if (const int n = threads(); n > 0) config.threads = n;  // the scheduler's, within the CPUs
  Laboratory lab(std::move(specimen), spec.cell, {spec.material, spec.wall_material}, 1, model, config);
  lab.set_overlap_limit(spec.overlap_limit);

  RealisationResult out;
  auto sink = [&](const LabRecord& r) {
    out.records.push_back(r);
    if (on_record) on_record(r);
    for (double e : spec.vtk_strains) {
      if (std::abs(e - r.nominal_strain) > 1e-9 || (e == 0.0 && r.stage != "isotropic")) continue;
      // The snapshot's four files, then the realisation's collection rebuilt from every snapshot
      // in the directory (a resumed realisation's earlier ones included), written whole.
      std::filesystem::create_directories(spec.vtk_directory);
      const std::string prefix = format_text("case%d_rep%d_", case_index, replicate);
      write_snapshot(lab.simulation().state(),
                     spec.vtk_directory + "/" + prefix + format_text("%s_%.4f", r.stage.c_str(), e),
                     spec.name + " case " + std::to_string(case_index) + " replicate " + std::to_string(replicate) +
                         ", " + r.stage + " at axial strain " + format_text("%g", e));
      write_collection(spec.vtk_directory + "/" + format_text("case%d_rep%d.pvd", case_index, replicate),
                       snapshots_in(spec.vtk_directory, prefix));
    }
  };
  // Checkpoints: resume from a valid one; save at the laboratory's safe points when the time has
  // come or a signal asks, and stop after saving on a signal.
  std::size_t first_stage = 0;
  double worked = 0.0;                           // wall-clock time of earlier sessions of this realisation [s]
  double stage_worked = 0.0;                     // of the running stage in earlier sessions [s]
  auto stage_t0 = t0;                            // when the running stage began in this session
  auto last = std::chrono::steady_clock::now();  // of the last checkpoint
  const std::optional<CheckpointSettings> stamped = stamped_settings(checkpoints, spec);
  if (stamped) checkpoints = &*stamped;
  if (checkpoints) {
    const CheckpointKey key{case_index, replicate, seed};
    if (const auto payload = read_checkpoint(*checkpoints, key)) {
      try {
        ArchiveReader a(*payload);
        lab.load(a);
        load_partial(a, out);
        a.value(worked);
        a.value(stage_worked);
        if (!a.done() || lab.cursor().stage < 0 || lab.cursor().stage >= static_cast<int>(spec.stages.size()) ||
            out.stages.size() != static_cast<std::size_t>(lab.cursor().stage) ||
            out.stage_seconds.size() != out.stages.size())
          throw std::runtime_error("inconsistent content");
        first_stage = static_cast<std::size_t>(lab.cursor().stage);
        out.resumed_stage = lab.cursor().stage;
      } catch (const std::exception& e) {
        // A payload that passed the checksum but does not fit: start again from a fresh laboratory.
        std::fprintf(stderr, "sdem run: warning: ignoring checkpoint %s (%s); case %d replicate %d starts again\n",
                     checkpoint_path(*checkpoints, key).c_str(), e.what(), case_index, replicate);
        return run_realisation(spec, seed, case_index, replicate, on_record, nullptr, threads);
      }
    }
  }
  if (checkpoints || threads) {
    lab.set_safe_point(
        [&] {
          if (threads)
            if (const int n = threads(); n > 0) lab.simulation().set_threads(n);
          if (!checkpoints) return;
          const CheckpointKey key{case_index, replicate, seed};
          const bool stop = checkpoints->interrupt && checkpoints->interrupt->load();
          const auto now = std::chrono::steady_clock::now();
          const bool due = checkpoints->every_seconds > 0.0 &&
                           std::chrono::duration<double>(now - last).count() >= checkpoints->every_seconds;
          if (!stop && !due) return;
          ArchiveWriter a;
          lab.save(a);
          save_partial(a, out);
          a.value(worked + std::chrono::duration<double>(now - t0).count());
          a.value(stage_worked + std::chrono::duration<double>(now - stage_t0).count());
          write_checkpoint(*checkpoints, key, a.bytes());
          last = std::chrono::steady_clock::now();
          if (stop) throw Interrupted("interrupted; checkpoint written");
        },
        checkpoints ? checkpoints->interrupt : nullptr);
  }
  for (std::size_t i = first_stage; i < spec.stages.size(); ++i) {
    const Stage& stage = spec.stages[i];
    if (const auto* iso = std::get_if<IsotropicStage>(&stage))
      out.stages.push_back(lab.isotropic(iso->spec, sink));
    else if (const auto* oed = std::get_if<OedometerStage>(&stage))
      out.stages.push_back(lab.oedometer(oed->spec, sink));
    else if (const auto* stiff = std::get_if<StiffnessStage>(&stage))
      out.stages.push_back(lab.stiffness(stiff->spec, sink));
    else
      out.stages.push_back(lab.triaxial(std::get<TriaxialStage>(stage).spec, sink));
    out.stage_seconds.push_back(stage_worked + seconds_since(stage_t0));
    stage_worked = 0.0;
    stage_t0 = std::chrono::steady_clock::now();
  }
  out.peak_overlap = lab.peak_overlap();
  out.seconds = worked + seconds_since(t0);
  return out;
}

}  // namespace sdem
