#pragma once
/// Per-contact state, as structure of arrays: candidate pairs of the Verlet list with their
/// history (kept across rebuilds, reset when the pair leaves the law's reach), their cached pair
/// constants, and the forces of the last evaluation (one slot per contact: disjoint writes).
#include "engine/contact/normal.hpp"
#include "engine/core/types.hpp"

#include <vector>

namespace sdem {

struct ContactSet {
  // Keys: sphere-sphere pairs (first < second), or (sphere, wall index) for wall contacts.
  std::vector<Index> first;
  std::vector<Index> second;

  // History, keyed by the pair.
  std::vector<Vec3> tangential;  ///< tangential spring displacement xi [m]
  std::vector<Vec3> rolling;     ///< relative rolling rotation [rad] (empty without rolling)

  // Constants cached when the pair enters the list.
  std::vector<double> effective_radius;  ///< R* [m]
  std::vector<double> effective_mass;    ///< m* [kg]
  std::vector<double> roughness;         ///< sigma of the pair, eq. 8 [m]
  std::vector<double> mu;                ///< mu of the pair, eq. 18 [-]
  std::vector<double> reach;             ///< gap at which the law starts to act [m]
  std::vector<Index> properties;         ///< index into the PairTable (a * n_materials + b)

  // Results of the last force evaluation.
  std::vector<Vec3> force;           ///< total force on `first` [N]
  std::vector<Vec3> torque_first;    ///< torque on `first` [N m]
  std::vector<Vec3> torque_second;   ///< torque on `second` [N m] (unused for walls)
  std::vector<double> normal_force;  ///< normal force incl. damping, >= 0 [N]
  std::vector<double> stiffness;     ///< dF/d(delta) of the normal law [N/m]
  std::vector<double> overlap;       ///< delta [m], negative across a gap
  std::vector<ContactCase> regime;   ///< branch of the normal law, none if out of reach

  std::size_t size() const noexcept { return first.size(); }
  /// Number of contacts inside the law's reach at the last evaluation.
  std::size_t active() const noexcept;
  /// Resizes every per-contact array to n (history arrays too; rolling only if `with_rolling`).
  void resize(std::size_t n, bool with_rolling);
};

}  // namespace sdem
