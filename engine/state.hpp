#pragma once
/// The state of one DEM run as plain data: the spheres, the cell, the walls and their servos, the
/// materials and their pair table, the contact laws, the contact sets and who touches whom. The
/// orchestrator (simulation.hpp) advances it; measurements (measure/) read it. The free functions
/// below are the queries several layers share, each written once.
#include "engine/boundary/domain.hpp"
#include "engine/contact/contact_set.hpp"
#include "engine/contact/laws.hpp"
#include "engine/contact/pair_mixing.hpp"
#include "engine/core/archive.hpp"
#include "engine/core/material.hpp"
#include "engine/core/types.hpp"
#include "engine/particles/particles.hpp"
#include "engine/walls/wall.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace sdem {

/// Which contacts each sphere takes part in (rebuilt with the contact sets).
struct Incidence {
  /// Pair contacts of sphere p: entries [start[p], start[p+1]) of `entries`, sorted by contact
  /// index; entry = 2k for contact k as `first`, 2k + 1 as `second`.
  std::vector<Index> start, entries;
  /// Wall contacts of sphere p: [wall_start[p], wall_start[p+1]) (wall contacts are sorted by sphere).
  std::vector<Index> wall_start;
};

struct State {
  Particles particles;
  Domain domain;
  std::vector<Wall> walls;
  std::array<CellServo, 3> cell_servo{};  ///< stress control of the periodic axes
  std::vector<Material> materials;
  PairTable material_pairs;  ///< from `materials`
  ContactModel model;
  ContactSet pairs;       ///< sphere-sphere candidate pairs (Verlet list) with history
  ContactSet wall_pairs;  ///< sphere-wall candidates with history
  Incidence incidence;
  std::vector<Vec3> wall_force;  ///< net force of the spheres on each wall [N]
  double time = 0.0;             ///< [s]
  double dt = 0.0;               ///< time step [s]
  std::uint64_t steps = 0;
};

/// Every field of the state but the contact model and the pair table (which follow from the
/// study and the materials), for checkpoints; load() rebuilds the pair table.
void save(ArchiveWriter& a, const State& s);
void load(ArchiveReader& a, State& s);

/// Checks materials, particles, the cell and the walls (InputError naming the field or particle).
void validate(const State& s);

/// Constants of one contact, from its two bodies (contact/pair_mixing.hpp).
struct ContactConstants {
  double effective_radius;  ///< R* [m]
  double effective_mass;    ///< m* [kg]
  double roughness;         ///< sigma, eq. 8 [m]
  double reach;             ///< gap at which the law starts to act [m]
  Index properties;         ///< flat index into the PairTable
};

/// Constants of the sphere pair (a, b), and of sphere p against wall w.
ContactConstants pair_constants(const State& s, Index a, Index b);
ContactConstants wall_constants(const State& s, Index p, Index w);
/// The normal law's answer for a contact with these constants at this overlap [m].
NormalResult normal_response(const State& s, const ContactConstants& c, double overlap);
/// Viscous coefficient gamma = a_d sqrt(m* k) of a contact of normal stiffness k [N s/m].
double damping_coefficient(const State& s, const ContactConstants& c, double stiffness);
/// Unit normal of pair contact k, from `second` to `first` (minimum image).
Vec3 pair_normal(const State& s, std::size_t k);
/// Unit normal of wall contact k, from the wall into the sphere.
Vec3 wall_normal(const State& s, std::size_t k);

/// Extent of the sample along each axis: the periodic cell, the walls, or the particles.
struct SampleBox {
  Vec3 lo;      ///< [m]
  Vec3 length;  ///< [m]
  double volume() const noexcept { return length.prod(); }
};
/// Periodic cell on periodic axes, between walls where an axis has two opposite walls, the
/// particles' bounding box (x +- r) otherwise.
SampleBox sample_box(const State& s);
/// Area of wall w within the sample box [m^2], and its normal stress [Pa] (compression +).
double wall_area(const State& s, std::size_t w);
double wall_stress(const State& s, std::size_t w);

/// Stable time-step estimates [s].
struct TimeStepEstimate {
  double rayleigh;  ///< pi r_min sqrt(rho/G) / (0.1631 nu + 0.8766) of the smallest particle [s]
  /// 2 / omega_max (sqrt(1 + zeta^2) - zeta), omega_max^2 bounded by the largest sum over a
  /// sphere's contacts of each contact's normal, tangential-rotational and rolling stiffness over
  /// mass or inertia; zeta the largest damping ratio (inf without contacts) [s]
  double contact;
  double stable() const noexcept { return rayleigh < contact ? rayleigh : contact; }
};
/// From the smallest particle and the contacts of the last force evaluation (their k_n at the
/// current overlap, k_t of the last step).
TimeStepEstimate time_step_estimate(const State& s);

}  // namespace sdem
