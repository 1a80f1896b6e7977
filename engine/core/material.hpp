#pragma once
/// Materials and the effective properties of a pair of materials.
#include <string>
#include <vector>

namespace sdem {

/// Bulk and surface properties of one material. Walls refer to a material too.
struct Material {
  std::string name = "default";
  double density = 2650.0;         ///< rho [kg/m^3]
  double youngs_modulus = 5e9;     ///< E [Pa]
  double poisson_ratio = 0.3;      ///< nu [-]
  double friction = 0.5;           ///< Coulomb sliding friction coefficient [-]
  double restitution = 0.5;        ///< normal coefficient of restitution e in (0, 1] [-]
  double rolling_friction = 0.0;   ///< rolling resistance coefficient mu_r [-] (0 = none)
  double gw_mu = 10.0;             ///< roughness parameter mu of eq. 18 [-] (rough-gw law)
  double asperity_density = 0.0;   ///< N of eq. 18 [1/m^2]; >0 selects mu from eq. 18
  double asperity_radius = 0.0;    ///< beta of eq. 18 [m]
};

/// Properties of the contact between two materials, computed once (docs/PHYSICS.md, "Pairs").
struct PairProperties {
  double effective_modulus = 0.0;        ///< E*, 1/E* = sum (1 - nu_i^2) / E_i [Pa]
  double effective_shear_modulus = 0.0;  ///< G*, 1/G* = sum 2 (2 - nu_i)(1 + nu_i) / E_i [Pa]
  double friction = 0.0;                 ///< sliding friction [-]: min of the two
  double rolling_friction = 0.0;         ///< rolling resistance [-]: min of the two
  double restitution = 1.0;              ///< e [-]: geometric mean of the two
  double damping_ratio = 0.0;            ///< a_d of gamma = a_d sqrt(m* k) [-], from e
  double gw_mu = 10.0;                   ///< mu [-]: mean of the two (rough-gw law)
  double asperity_density = 0.0;         ///< N [1/m^2]: mean of the two
  double asperity_radius = 0.0;          ///< beta [m]: mean of the two
};

/// Validates a material (throws InputError naming the field, prefixed with `where`).
void validate(const Material& m, const std::string& where);

/// Effective properties of a pair of materials.
PairProperties combine(const Material& a, const Material& b);

/// A dense table of pair properties for every ordered pair of materials.
class PairTable {
 public:
  PairTable() = default;
  explicit PairTable(const std::vector<Material>& materials);
  const PairProperties& operator()(unsigned a, unsigned b) const noexcept {
    return table_[a * count_ + b];
  }
  /// By flat index a * count() + b.
  const PairProperties& operator[](unsigned flat) const noexcept { return table_[flat]; }
  unsigned count() const noexcept { return count_; }

 private:
  unsigned count_ = 0;
  std::vector<PairProperties> table_;
};

}  // namespace sdem
