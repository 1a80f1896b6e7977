#pragma once
/// The keys of a study file, each declared once (ensemble/study/keys.hpp): the engine's specs
/// list their own parameters (Material, SizeSpec, RoughnessSpec, IsotropicSpec, LoadingSpec,
/// StiffnessSpec, the laws' Params); the lists below declare the rest and the keys whose value is
/// a structure (`v.custom`, read and written by the reader and writer of their section). The
/// reader, the refusal of unknown keys, the normalised study and docs/STUDY.md follow.
#include "ensemble/study/keys.hpp"
#include "ensemble/study/study.hpp"

#include <limits>
#include <string>
#include <vector>

namespace sdem {

inline constexpr std::array<std::string_view, 3> kCellNames = {"walls", "periodic-lateral", "periodic"};

/// The top level of a study.
struct TopLevelKeys {
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.text("name", s.name, "name of the study");
    v.text("notes", s.notes, "the choices of the study and their reasons");
    v.count("seed", s.seed, 0, std::numeric_limits<std::int64_t>::max(), "study seed of every random stream");
    v.count("realisations", s.realisations, 1, 100000,
            "replicates per case (with `stopping`: the minimum, at least 2)");
    v.text("database", s.database, "output database (docs/DATABASE.md), by default NAME.db; `--db` overrides it");
    v.flag("paired", s.paired,
           "replicate r draws the same sizes, positions and roughness factors in every case (streams keyed by "
           "seed, replicate and stream; `false` adds the case index to the key)");
    v.custom("material", "", "see `material`", "object", "the spheres' material");
    v.custom("wall_material", "", "`material` with friction 0", "object", "the walls' material");
    v.custom("particles", "", "see `particles`", "object", "count and radius distribution");
    v.custom("roughness", "", "see `roughness`", "object", "per-sphere roughness");
    v.custom("contact", "", "see `contact`", "object", "the contact law");
    v.custom("specimen", "", "see `specimen`", "object", "cell and generation box");
    v.custom("stages", "", "**required**", "non-empty array, the first `isotropic`", "the loading path");
    v.custom("simulation", "", "see `simulation`", "object", "numerical settings");
    v.custom("sweep", "", "`{}`", "object", "parameters that vary between cases (`sweep`)");
    v.custom("vtk", "", "see `vtk`", "object", "spheres, contact network and cell snapshots for ParaView");
    v.custom("stopping", "", "none", "object", "stop each case when its band is narrow enough (`stopping`)");
    v.custom("links", "", "none", "object", "keys that take another key's value in every case (`links`)");
    v.custom("replication", "", "none", "`{\"packings\": P, \"roughness_draws\": R}`",
             "packings and roughness draws told apart: P x R realisations per case, the draws nested in the "
             "packings (`replication`)");
    v.custom("labels", "", "none", "object",
             "names of the swept values in plots and the report, e.g. `{\"/roughness/relative\": {\"0\": "
             "\"smooth\"}}`; not part of the study's identity, like `notes` (`labels`)");
    v.custom("design", "", "none", "object",
             "a table of points or a space-filling design (Sobol', Halton, Latin hypercube), each point in each "
             "case of the sweep (`design`)");
  }
};

/// "particles".
struct ParticleKeys {
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.count("count", s.count, 1, 100'000'000, "number of spheres");
    v.custom("radius", "", "see `particles/radius`", "object", "the radius distribution");
  }
};

/// "particles/radius": the size distribution and its table.
struct RadiusKeys {
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    SizeSpec::for_each_parameter(s, v);
    v.custom("table", "", "none", "`[{\"radius\": m, \"fraction\": -}, ...]`",
             "the `table` distribution: radii [m] > 0 and their number fractions >= 0 (normalised; not all 0)");
  }
};

/// "contact": the normal law by name, the rolling spring, then the law's own parameters.
struct ContactKeys {
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.custom("normal", "-", "`\"rough-gw\"`", "`hertz`, `rough-gw`", "the normal contact law");
    v.flag("rolling", s.rolling, "the rolling resistance spring (uses the materials' `rolling_friction`)");
  }
};

/// "specimen".
struct SpecimenKeys {
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.choice("cell", s.cell, kCellNames,
             "`walls`: six walls; `periodic-lateral`: periodic x and y, walls at bottom and top; `periodic`: "
             "periodic x, y and z, no walls");
    v.custom("aspect", "-", "`[1, 1, 2]`", "three numbers > 0", "proportions of the generation box");
    v.number("solid_fraction", s.solid_fraction, "-",
             Bound::within(0.0, 0.45, "(]", ": random placement jams near 0.38; the isotropic stage densifies"),
             "initial solid fraction of the generation box");
  }
};

/// Every stage: "type", then the keys of its kind.
struct StageTypeKeys {
  template <class Self, class V>
  static void for_each_parameter(Self&, V&& v) {
    v.custom("type", "-", "`\"isotropic\"`", "`isotropic`, `oedometer`, `triaxial`, `stiffness`",
             "the kind of stage (the first is `isotropic`, and only the first)");
  }
};
/// A stage whose keys are "type" and its spec's parameters.
template <class Spec>
struct StageKeysOf {
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    StageTypeKeys::for_each_parameter(s, v);
    Spec::for_each_parameter(s, v);
  }
};
using IsotropicStageKeys = StageKeysOf<IsotropicSpec>;
using LoadingStageKeys = StageKeysOf<LoadingSpec>;
struct StiffnessStageKeys {
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    StageTypeKeys::for_each_parameter(s, v);
    v.custom("pressures", "Pa", "**required**", "at least 2, > 0, strictly ascending",
             "the re-consolidation targets, in order");
    StiffnessSpec::for_each_parameter(s, v);
  }
};

/// "simulation".
struct SimulationKeys {
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.number("time_step_safety", s.time_step_safety, "-", Bound::within(0.0, 1.0, "(]"),
             "fraction of the stable time step (docs/PHYSICS.md, \"Integration\" and \"Time-step margin\"; "
             "re-evaluated every 100 steps)");
    v.number("skin", s.skin, "m", Bound::at_least(0.0, " (0 = r_min / 4)"), "neighbour-list skin (0 = r_min / 4)");
    v.count("threads", s.threads, 1, 1024,
            "threads inside one realisation. An ensemble is fastest with 1 (`sdem run --threads N` runs N "
            "realisations at once); more pay off for one large realisation (docs/PERFORMANCE.md, \"Threads\"). "
            "The results are the same bits for any value");
    v.number("max_overlap", s.overlap_limit, "-", Bound::within(0.0, 1.0, "(]", ", a fraction of the smaller radius"),
             "the overlap limit: a realisation fails when an overlap exceeds this fraction of the smaller radius (of "
             "the sphere, for a wall contact), checked every step; the records' `max_overlap` and the scalar "
             "`peak_overlap` show how close a realisation came. Hertz is a small-strain theory: above ~0.1 its "
             "forces are an extrapolation, and the default stops a run well before spheres pass through each other");
  }
};

/// "vtk".
struct VtkKeys {
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.text("directory", s.vtk_directory,
           "where the snapshots go: `caseC_repR_STAGE_STRAIN_{spheres,contacts,walls,cell}.vtp` and one "
           "`caseC_repR.pvd` collection per realisation (docs/DATABASE.md, \"VTK snapshots\")");
    v.custom("strains", "-", "`[]`", "axial strains >= 0",
             "snapshots at these grid strains (0: the end of the isotropic stage)");
  }
};

/// "stopping" (StoppingRule).
struct StoppingKeys {
  template <class Self, class V>
  static void for_each_parameter(Self& s, V&& v) {
    v.custom("quantity", "-", "**required**",
             "a scalar (`porosity_initial`, ...) or a recorded quantity (`porosity`, ...; docs/DATABASE.md)",
             "what the band is of; for a curve every grid point of the loading stages must meet the target");
    v.custom("kind", "-", "`\"mean\"`", "`mean`, `simultaneous`",
             "the band: the pointwise t-interval of the mean, or the simultaneous band over each loading stage "
             "(docs/STATISTICS.md)");
    v.number("half_width", s.half_width, "", Bound::above(0.0, " (the quantity's unit)"),
             "target half-width in the quantity's unit; give this or `relative_half_width`");
    v.number("relative_half_width", s.relative_half_width, "-", Bound::within(0.0, 1.0, "()"),
             "target as a fraction of the largest |mean| over the curve (of |mean| for a scalar)");
    v.number("level", s.level, "-", Bound::within(0.0, 1.0, "()"), "confidence level of the band");
    v.count("max_realisations", s.max_realisations, 2, 100000,
            "replicates run at most per case, failed ones included (>= `realisations`)");
  }
};

/// One table of docs/STUDY.md: the keys at `path`.
struct KeySection {
  std::string path;  ///< "/", "/material", "/stages/* (isotropic)", ...
  std::vector<KeyDoc> rows;
};
/// Every table of docs/STUDY.md, in the page's order.
std::vector<KeySection> study_key_sections();
/// A section's table as Markdown.
std::string key_table_markdown(const std::vector<KeyDoc>& rows);

}  // namespace sdem
