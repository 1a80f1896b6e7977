#pragma once
/// The simulation owns the state of one DEM run. step() = neighbours -> contacts -> walls/servo
/// -> integrate (velocity Verlet). Results do not depend on the number of threads, bit for bit:
/// every parallel loop writes disjoint slots and per-particle sums run in a fixed order.
#include "engine/boundary/domain.hpp"
#include "engine/contact/contact_model.hpp"
#include "engine/contact/contact_set.hpp"
#include "engine/core/material.hpp"
#include "engine/core/types.hpp"
#include "engine/neighbor/neighbor_list.hpp"
#include "engine/particles/particles.hpp"
#include "engine/walls/wall.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace sdem {

struct SimulationConfig {
  double time_step = 0.0;         ///< dt [s]; 0 = time_step_safety x the stable estimate
  double time_step_safety = 0.2;  ///< fraction of the stable estimate used when dt = 0 [-]
  double skin = 0.0;              ///< Verlet skin [m]; 0 = 0.25 x the smallest radius
  Vec3 gravity = Vec3::Zero();    ///< body acceleration [m/s^2]
  double local_damping = 0.0;     ///< Cundall's non-viscous damping coefficient in [0, 1) [-]
  int threads = 1;                ///< worker threads inside this run; 0 = all cores
  bool reorder = true;            ///< sort particles by cell at each neighbour rebuild (locality)
};

/// Stable time-step estimates [s].
struct TimeStepEstimate {
  double rayleigh;  ///< pi r_min sqrt(rho/G) / (0.1631 nu + 0.8766) of the smallest particle [s]
  double contact;   ///< 2 sqrt(m*/k) of the stiffest current contact (inf without contacts) [s]
  double stable() const noexcept { return rayleigh < contact ? rayleigh : contact; }
};

/// Extent of the sample along one axis: the periodic cell, the walls, or the particles.
struct SampleBox {
  Vec3 lo;      ///< [m]
  Vec3 length;  ///< [m]
  double volume() const noexcept { return length.prod(); }
};

class Simulation {
 public:
  Simulation(Particles particles, Domain domain, std::vector<Material> materials,
             ContactModel model, SimulationConfig config, std::vector<Wall> walls = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Advances one time step.
  void step();
  /// Advances n steps.
  void run(std::uint64_t n);

  const Particles& particles() const noexcept { return particles_; }
  /// Internal index of the particle with user id `id` (particles are reordered for locality at
  /// neighbour rebuilds; ids are stable). Linear search.
  std::size_t find(Index id) const;
  /// Mutable access for set-up (velocities, positions). Call invalidate() after moving spheres.
  Particles& particles() noexcept { return particles_; }
  /// Forces a neighbour rebuild and force evaluation before the next step.
  void invalidate() noexcept { needs_rebuild_ = true; }

  const Domain& domain() const noexcept { return domain_; }
  /// Sets the strain rate of the periodic cell [1/s] (diagonal, periodic axes only).
  void set_strain_rate(const Vec3& rate);
  std::array<CellServo, 3>& cell_servo() noexcept { return cell_servo_; }

  std::vector<Wall>& walls() noexcept { return walls_; }
  const std::vector<Wall>& walls() const noexcept { return walls_; }
  /// Net force the particles exert on wall w [N], and its normal stress [Pa] (compression +).
  const Vec3& wall_force(std::size_t w) const { return wall_force_[w]; }
  double wall_stress(std::size_t w) const;
  double wall_area(std::size_t w) const;

  const std::vector<Material>& materials() const noexcept { return materials_; }
  const PairTable& pair_table() const noexcept { return pairs_table_; }
  const ContactModel& model() const noexcept { return model_; }
  const SimulationConfig& config() const noexcept { return config_; }

  const ContactSet& pair_contacts() const noexcept { return pairs_; }
  const ContactSet& wall_contacts() const noexcept { return wall_pairs_; }

  /// Constants of the sphere pair (a, b), and of sphere p against wall w.
  ContactConstants pair_constants(Index a, Index b) const;
  ContactConstants wall_constants(Index p, Index w) const;
  /// The normal law's answer for a contact with these constants at this overlap [m].
  NormalResult normal_response(const ContactConstants& c, double overlap) const;
  /// Viscous coefficient gamma = a_d sqrt(m* k) of a contact of normal stiffness k [N s/m].
  double damping_coefficient(const ContactConstants& c, double stiffness) const;
  /// Unit normal of pair contact k, from `second` to `first` (minimum image).
  Vec3 pair_normal(std::size_t k) const;
  /// Unit normal of wall contact k, from the wall into the sphere.
  Vec3 wall_normal(std::size_t k) const;

  double time() const noexcept { return time_; }
  std::uint64_t steps_done() const noexcept { return steps_; }
  std::uint64_t rebuilds() const noexcept { return rebuilds_; }
  double time_step() const noexcept { return dt_; }
  /// Sets dt [s]; refuses one above the stable estimate (InputError naming `time_step`).
  void set_time_step(double dt);
  void set_local_damping(double lambda);
  /// Sets friction of every material pair (preparation stages may differ from the test).
  void set_friction(double friction);
  /// Replaces the materials (same count; validated; the law is re-bound to them).
  void set_materials(std::vector<Material> materials);
  double skin() const noexcept { return skin_; }

  /// Stable time step from the smallest particle and the stiffest current contact.
  TimeStepEstimate time_step_estimate();
  /// The sample's extent: periodic cell on periodic axes, between walls where an axis has two
  /// opposite walls, the particles' bounding box (x +- r) otherwise.
  SampleBox sample_box() const;

  /// Evaluates forces for the current state without moving anything (for measurements after
  /// set-up changes).
  void compute_forces();

 private:
  void initialise();
  bool needs_rebuild() const;
  void rebuild();
  void reorder(const std::vector<Index>& order);
  void rebuild_pairs();
  void cache_pair_terms();
  void rebuild_wall_pairs();
  void build_incidence();
  void kick_drift();
  void evaluate_forces(bool kick);
  void update_servos();
  double wall_cutoff_reach(std::size_t p, std::size_t w) const;

  Particles particles_;
  Domain domain_;
  std::vector<Material> materials_;
  PairTable pairs_table_;
  ContactModel model_;
  SimulationConfig config_;
  std::vector<Wall> walls_;
  std::array<CellServo, 3> cell_servo_{};

  double dt_ = 0.0;
  double skin_ = 0.0;
  double max_cutoff_ = 0.0;
  double time_ = 0.0;
  std::uint64_t steps_ = 0;
  std::uint64_t rebuilds_ = 0;
  bool initialised_ = false;
  bool needs_rebuild_ = true;

  NeighborList neighbors_;
  ContactSet pairs_;
  ContactSet wall_pairs_;
  // Per particle: contacts it takes part in, sorted by contact index; entry = 2k (+1 as second).
  std::vector<Index> incident_start_, incident_;
  std::vector<Index> wall_start_;  // wall contacts of particle p: [wall_start_[p], wall_start_[p+1])
  std::vector<Vec3> wall_force_;

  // Rebuild bookkeeping.
  std::vector<Vec3> position_at_build_;
  Vec3 length_at_build_ = Vec3::Ones();
  std::vector<double> wall_at_build_;
  double max_displacement2_ = 0.0;  // max |u|^2 since the last build, from the drift

  // The force loop's copy of the particle data, one 32-byte record per sphere: (x, y, z, r),
  // (vx, vy, vz, m), (wx, wy, wz, 0). One vector load per sphere and lane instead of eleven
  // scalar loads. Refreshed by the drift, and fully after rebuilds and external changes.
  struct alignas(32) Quad {
    double v[4];
  };
  void pack();
  std::vector<Quad> quad_x_, quad_v_, quad_w_;
  bool packed_stale_ = true;

  struct Parallel;
  std::unique_ptr<Parallel> parallel_;
};

}  // namespace sdem
