#pragma once
/// The virtual laboratory: a specimen in a cell (six walls, or periodic lateral boundaries with
/// rigid top and bottom walls), brought to an isotropic stress and then loaded by 1D
/// consolidation (oedometer) or drained triaxial compression, with records at fixed increments
/// of axial strain. Engine-level: no I/O; records go to a callback. docs/PHYSICS.md, "Laboratory".
#include "engine/contact/laws.hpp"
#include "engine/core/material.hpp"
#include "engine/measure/measure.hpp"
#include "engine/setup/specimen.hpp"
#include "engine/simulation.hpp"

#include <functional>
#include <memory>
#include <string>

namespace sdem {

enum class CellKind {
  walls,             ///< (a) a box of six rigid walls
  periodic_lateral,  ///< (b) periodic x and y (a deformable periodic cell), walls at bottom and top (z)
};

/// One record of a stage (the same strain grid in every realisation).
struct LabRecord {
  std::string stage;                 ///< "isotropic", "oedometer", "triaxial"
  int stage_index = 0;               ///< index of the stage in the laboratory's sequence (0 = the first)
  double nominal_strain = 0.0;       ///< grid point of axial strain since the start of the first loading stage,
                                     ///< cumulative over the test [-] (end of isotropic: 0)
  double axial_strain = 0.0;         ///< -(H - H0) / H0, H0 at the start of the first loading stage, compression + [-]
  double volumetric_strain = 0.0;    ///< -(V - V0) / V0, V0 likewise, compression + [-]
  Mat3 stress_walls = Mat3::Zero();  ///< wall stresses per axis (diagonal) [Pa]
  Mat3 stress_contacts = Mat3::Zero();  ///< Love-Weber [Pa]
  double porosity = 0.0;
  Coordination coordination{};
  CaseStatistics cases;
  double unbalanced = 0.0;
  double kinetic_energy = 0.0;   ///< [J]
  double inertial_number = 0.0;  ///< edot d_mean sqrt(rho / p), edot the true strain rate v_rel / H [-]
  std::uint64_t step = 0;
  double time = 0.0;  ///< [s]
};
using RecordSink = std::function<void(const LabRecord&)>;

struct StageSummary {
  std::uint64_t steps = 0;
  double max_inertial_number = 0.0;
  bool quasi_static = true;  ///< false when the inertial number exceeded the stage's limit
};

struct IsotropicSpec {
  double pressure = 5e5;     ///< p0, compression + [Pa]
  double tolerance = 0.01;   ///< every principal stress within this fraction of p0 [-]
  double unbalanced = 1e-3;  ///< unbalanced-force ratio below this [-]
  std::uint64_t max_steps = 2'000'000;
  double max_wall_speed = 0.0;      ///< [m/s]; 0 = 1e-3 x the box size per 1e3 steps
  double relaxation = 0.2;          ///< servo relaxation [-]
  double local_damping = 0.3;       ///< Cundall damping during the stage [-]
  double friction = -1.0;           ///< friction during preparation; < 0 keeps the material's
  std::uint64_t check_every = 100;  ///< steps between equilibrium checks
};

struct LoadingSpec {
  double axial_strain_rate = 0.0;     ///< nominal rate, constant wall speed [1/s]; 0 = a constant true rate
                                      ///< v_rel / H at which the inertial number is max_inertial_number
  double final_strain = 0.2;          ///< axial strain at the end, cumulative since the first loading stage [-]
  double record_every = 0.005;        ///< axial strain between records [-]
  double confining = 5e6;             ///< sigma_3 of the triaxial test [Pa] (lateral servo)
  double max_inertial_number = 1e-3;  ///< the default rate keeps I at this value; above it the stage is flagged
  double local_damping = 0.0;         ///< Cundall damping during loading [-]
  double relaxation = 0.2;            ///< lateral servo relaxation (triaxial) [-]
};

class Laboratory {
 public:
  /// Walls use material `wall_material` (frictionless by default in the studies).
  Laboratory(Specimen specimen, CellKind cell, std::vector<Material> materials, Index wall_material, ContactModel model,
             SimulationConfig config);

  StageSummary isotropic(const IsotropicSpec& spec, const RecordSink& sink);
  StageSummary oedometer(const LoadingSpec& spec, const RecordSink& sink);
  StageSummary triaxial(const LoadingSpec& spec, const RecordSink& sink);

  Simulation& simulation() noexcept { return *sim_; }
  /// The record of the current state (reference height and volume: the start of the first
  /// loading stage, or of the isotropic stage's end before it).
  LabRecord record(const std::string& stage, double nominal_strain, double strain_rate) const;
  double mean_diameter() const noexcept { return mean_diameter_; }

 private:
  StageSummary axial_loading(const std::string& stage, const LoadingSpec& spec, const RecordSink& sink,
                             const std::vector<int>& servo_walls);
  Mat3 sample_stress() const;
  void reset_reference();
  void check_finite(const std::string& stage) const;

  std::unique_ptr<Simulation> sim_;
  CellKind cell_;
  std::vector<Material> base_materials_;
  double mean_diameter_ = 0.0;
  double density_ = 0.0;
  double height0_ = 0.0, volume0_ = 0.0;
  int stage_index_ = -1;          // index of the running stage
  bool loading_started_ = false;  // the strain reference is fixed at the first loading stage
  double strain_reached_ = 0.0;   // nominal cumulative strain at the end of the last loading stage [-]
  // Wall indices (box_walls order): -x, +x, -y, +y, -z, +z; periodic cells have only -z, +z.
  int bottom_ = 4, top_ = 5;
};

}  // namespace sdem
