#pragma once
/// Materials: the bulk and surface properties of spheres and walls. Contact-law parameters (the
/// rough law's mu, asperity statistics) belong to the law, not here (contact/laws.hpp).
#include <string>

namespace sdem {

/// Bulk and surface properties of one material. Walls refer to a material too.
struct Material {
  std::string name = "default";
  double density = 2650.0;        ///< rho [kg/m^3]
  double youngs_modulus = 5e9;    ///< E [Pa]
  double poisson_ratio = 0.3;     ///< nu [-]
  double friction = 0.5;          ///< Coulomb sliding friction coefficient [-]
  double restitution = 0.5;       ///< normal coefficient of restitution e in (0, 1] [-]
  double rolling_friction = 0.0;  ///< rolling resistance coefficient mu_r [-] (0 = none)
};

/// Validates a material (throws InputError naming the field, prefixed with `where`).
void validate(const Material& m, const std::string& where);

}  // namespace sdem
