#pragma once
/// A study: one JSON document describing material, particles, roughness, contact law, specimen,
/// stages, recording, realisations, seed, output database and a sweep. docs/STUDY.md lists every
/// key with unit, default and range. Plain structs; the reader (reader.hpp) fills them.
#include "engine/contact/laws.hpp"
#include "engine/core/material.hpp"
#include "engine/loading/laboratory.hpp"
#include "engine/setup/specimen.hpp"
#include "ensemble/study/design.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace sdem {

struct IsotropicStage {
  IsotropicSpec spec;
};
struct OedometerStage {
  LoadingSpec spec;
};
struct TriaxialStage {
  LoadingSpec spec;
};
struct StiffnessStage {
  StiffnessSpec spec;
};
using Stage = std::variant<IsotropicStage, OedometerStage, TriaxialStage, StiffnessStage>;
/// The `type` of each alternative of Stage, in its order.
inline constexpr std::array<std::string_view, 4> kStageTypes = {"isotropic", "oedometer", "triaxial", "stiffness"};
static_assert(kStageTypes.size() == std::variant_size_v<Stage>);
inline std::string_view stage_type(const Stage& stage) { return kStageTypes[stage.index()]; }

/// One parameter of the sweep: a JSON pointer into the normalised study and its values.
struct SweepParameter {
  std::string path;  ///< e.g. "/roughness/relative"
  std::vector<nlohmann::json> values;
};

/// Optional stopping rule (docs/STUDY.md, "stopping"): each case runs replicates 0, 1, 2, ...
/// and stops at the first n >= `realisations` whose band of `quantity` is narrow enough, or when
/// `max_realisations` have been run (failed ones included).
struct StoppingRule {
  std::string quantity;              ///< a scalar, or a recorded quantity (every loading-stage grid point)
  std::string kind = "mean";         ///< "mean" (pointwise) or "simultaneous"
  double half_width = 0.0;           ///< target half-width in the quantity's unit (0: relative instead)
  double relative_half_width = 0.0;  ///< target relative to the largest |mean| over the curve [-]
  double level = 0.95;               ///< confidence level [-]
  int max_realisations = 200;        ///< replicates run at most, failed ones included
};

/// Optional nested replication (docs/STUDY.md, "replication"): each case runs packings x
/// roughness_draws realisations; replicate r is packing r / roughness_draws (its sizes and
/// positions) with roughness draw r mod roughness_draws (its per-sphere roughness factors).
struct Replication {
  int packings = 1;
  int roughness_draws = 1;
};

struct StudySpec {
  std::string name = "study";
  std::string notes;  ///< the study's choices and their reasons
  std::uint64_t seed = 1;
  int realisations = 1;
  std::string database = "study.db";
  bool paired = true;  ///< replicate r draws the same sizes and positions in every case

  Material material;       ///< the spheres
  Material wall_material;  ///< the walls (frictionless by default)
  std::size_t count = 1000;
  SizeSpec radius;
  RoughnessSpec roughness;
  /// The normal law and its parameters ("contact": {"normal": ..., its parameters}).
  NormalLawParams law = RoughGwParams{};
  bool rolling = false;
  /// The keys the study file gives under "contact"; the law's other parameters are its defaults,
  /// filled in again for a case whose sweep changes the law. Not part of the normalised study.
  std::vector<std::string> contact_written;

  CellKind cell = CellKind::periodic_lateral;
  Vec3 aspect = Vec3(1.0, 1.0, 2.0);
  double solid_fraction = 0.35;

  std::vector<Stage> stages;
  double time_step_safety = 0.2;  ///< [-]
  double skin = 0.0;              ///< [m]; 0 = r_min / 4
  int threads = 1;                ///< threads inside one realisation
  double overlap_limit = 0.25;    ///< the overlap guard (key max_overlap): fraction of the smaller radius (0, 1] [-]

  std::vector<SweepParameter> sweep;
  /// Optional design (docs/STUDY.md, "design"): its points, each in each case of the sweep.
  std::optional<Design> design;
  std::optional<StoppingRule> stopping;
  std::optional<Replication> replication;
  /// Linked keys ("links": {"/target": "/source"}): in every case the target takes the source's
  /// value, after the sweep (docs/STUDY.md, "links"). Sorted by target.
  std::vector<std::pair<std::string, std::string>> links;
  /// Names of the cases in plots and the report ("labels": {"/sweep/pointer": {"value": "label"}},
  /// docs/STUDY.md, "labels"), keyed by the value's normalised JSON text. Like `notes`, not part of
  /// the study's identity: editing them keeps a database's results.
  nlohmann::json labels = nlohmann::json::object();

  /// Optional particle snapshots (VTK, for ParaView) at these nominal axial strains of the
  /// loading stages (0 = the end of the isotropic stage), written to vtk_directory.
  std::vector<double> vtk_strains;
  std::string vtk_directory = "vtk";
};

}  // namespace sdem
