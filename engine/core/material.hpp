#pragma once
/// Materials: the bulk and surface properties of spheres and walls. Contact-law parameters (the
/// rough law's mu, asperity statistics) belong to the law, not here (contact/laws.hpp).
#include "engine/core/parameter.hpp"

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

  /// The properties by name (engine/core/parameter.hpp); `name` is a label, not a property.
  template <class Self, class V>
  static void for_each_parameter(Self& m, V&& v) {
    v.number("density", m.density, "kg/m^3", Bound::above(0.0), "rho, the mass density");
    v.number("youngs_modulus", m.youngs_modulus, "Pa", Bound::above(0.0), "E, Young's modulus");
    v.number("poisson_ratio", m.poisson_ratio, "-", Bound::within(-1.0, 0.5, "()"), "nu, Poisson's ratio");
    v.number("friction", m.friction, "-", Bound::at_least(0.0), "Coulomb sliding friction coefficient");
    v.number("restitution", m.restitution, "-", Bound::within(0.0, 1.0, "(]"),
             "normal coefficient of restitution e (damping, docs/PHYSICS.md)");
    v.number("rolling_friction", m.rolling_friction, "-", Bound::at_least(0.0),
             "rolling resistance coefficient mu_r (0 = no rolling resistance)");
  }
};

}  // namespace sdem
