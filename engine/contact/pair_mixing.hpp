#pragma once
/// The properties of a contact from those of its two bodies, each written once
/// (docs/PHYSICS.md, "Pairs"): E* and G* (eq. 28 and Mindlin), the combined roughness sigma of
/// eq. 8, R*, m*, and the mixing of friction, rolling friction and restitution. Templates on the
/// number type T serve the scalar and the vector force loops with the same expressions.
#include "engine/core/material.hpp"
#include "engine/core/simd.hpp"

#include <vector>

namespace sdem {

/// sigma of a pair, eq. 8: sqrt(sigma_a^2 + sigma_b^2) [m]. A wall is one body of the pair.
template <class T>
inline T combined_roughness(const T& sigma_a, const T& sigma_b) noexcept {
  return vsqrt(sigma_a * sigma_a + sigma_b * sigma_b);
}

/// R* = r_a r_b / (r_a + r_b) [m]; a wall counts as infinite radius (R* = r of the sphere).
template <class T>
inline T effective_radius(const T& r_a, const T& r_b) noexcept {
  return r_a * r_b / (r_a + r_b);
}

/// m* = m_a m_b / (m_a + m_b) [kg]; a wall counts as infinite mass (m* = m of the sphere).
template <class T>
inline T effective_mass(const T& m_a, const T& m_b) noexcept {
  return m_a * m_b / (m_a + m_b);
}

/// Properties of the contact between two materials, computed once.
struct PairProperties {
  double effective_modulus = 0.0;        ///< E*, 1/E* = sum (1 - nu_i^2) / E_i [Pa]
  double effective_shear_modulus = 0.0;  ///< G*, 1/G* = sum 2 (2 - nu_i)(1 + nu_i) / E_i [Pa]
  double friction = 0.0;                 ///< sliding friction [-]: min of the two
  double rolling_friction = 0.0;         ///< rolling resistance [-]: min of the two
  double restitution = 1.0;              ///< e [-]: geometric mean of the two
  double damping_ratio = 0.0;            ///< a_d of gamma = a_d sqrt(m* k) [-], from e
  double half_compliance = 0.0;          ///< 1 / (2 E*) [1/Pa]
};

/// Effective properties of a pair of materials.
PairProperties combine(const Material& a, const Material& b);

/// A dense table of pair properties for every ordered pair of materials.
class PairTable {
 public:
  PairTable() = default;
  explicit PairTable(const std::vector<Material>& materials);
  const PairProperties& operator()(unsigned a, unsigned b) const noexcept { return table_[a * count_ + b]; }
  /// By flat index a * count() + b.
  const PairProperties& operator[](unsigned flat) const noexcept { return table_[flat]; }
  unsigned count() const noexcept { return count_; }

 private:
  unsigned count_ = 0;
  std::vector<PairProperties> table_;
};

}  // namespace sdem
