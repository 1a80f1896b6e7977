#pragma once
/// Per-contact state, as structure of arrays: candidate pairs of the Verlet list with their
/// history (kept across rebuilds, reset when the pair leaves the law's reach) and the results of
/// the last force evaluation (one slot per contact: disjoint writes). Kept lean on purpose: the
/// force loop is limited by memory traffic, so constants (R*, m*, sigma, mu) are recomputed from
/// the particles instead of being stored per contact.
#include "engine/contact/normal.hpp"
#include "engine/core/types.hpp"

#include <vector>

namespace sdem {

/// A column of 3-vectors stored as three arrays (x, y, z), so that the force loop loads and
/// stores several contacts with vector instructions.
struct Vec3Column {
  std::vector<double> x, y, z;

  Vec3 operator[](std::size_t k) const noexcept { return Vec3(x[k], y[k], z[k]); }
  void set(std::size_t k, const Vec3& v) noexcept {
    x[k] = v.x();
    y[k] = v.y();
    z[k] = v.z();
  }
  void resize(std::size_t n) {
    x.resize(n);
    y.resize(n);
    z.resize(n);
  }
  std::size_t size() const noexcept { return x.size(); }
  bool empty() const noexcept { return x.empty(); }
};

struct ContactSet {
  // Keys: sphere-sphere pairs (first < second), or (sphere, wall index) for wall contacts.
  std::vector<Index> first;
  std::vector<Index> second;

  // History, keyed by the pair.
  Vec3Column tangential;  ///< elastic tangential force F_s on first from second [N] (incremental spring)
  std::vector<double> tangential_stiffness;  ///< k_t of the last step [N/m] (rescales F_s on unloading)
  Vec3Column rolling;     ///< relative rolling rotation [rad] (empty without rolling)

  // Pair constants cached at each rebuild for laws that use roughness (empty otherwise): sigma of
  // the pair (eq. 8) and the law's own pair terms (NormalKinematicsT).
  std::vector<double> roughness;        ///< [m]
  std::vector<double> inv_roughness;    ///< [1/m]
  std::vector<double> sigma_stiffness;  ///< [N/m]
  bool all_rough = false;               ///< every cached pair has roughness > 0

  // Results of the last force evaluation.
  Vec3Column force;           ///< total force on `first` [N]
  Vec3Column moment;          ///< n x F_t [N]: torque on a body = -(lever arm) x moment
  Vec3Column rolling_torque;  ///< rolling torque on `first` [N m] (empty without rolling)
  std::vector<double> overlap;       ///< delta [m], negative across a gap
  std::vector<ContactCase> regime;   ///< branch of the normal law, none if out of reach

  std::size_t size() const noexcept { return first.size(); }
  /// Number of contacts inside the law's reach at the last evaluation.
  std::size_t active() const noexcept;
  /// Resizes every per-contact array to n (rolling arrays only if `with_rolling`).
  void resize(std::size_t n, bool with_rolling);
};

/// Constants of one contact, recomputed from the two bodies when needed.
struct ContactConstants {
  double effective_radius;  ///< R* [m]
  double effective_mass;    ///< m* [kg]
  double roughness;         ///< sigma, eq. 8 [m]
  double mu;                ///< mu, eq. 18 [-]
  double reach;             ///< gap at which the law starts to act [m]
  Index properties;         ///< flat index into the PairTable
};

}  // namespace sdem
