#pragma once
/// The contact model assembled from parts. Dispatch happens once per force loop (std::visit
/// around a templated kernel), never per contact. To add a law see docs/PHYSICS.md, "Adding a
/// contact law".
#include "engine/contact/hertz.hpp"
#include "engine/contact/rolling.hpp"
#include "engine/contact/rough_gw.hpp"
#include "engine/contact/tangential.hpp"

#include <string>
#include <variant>
#include <vector>

namespace sdem {

using NormalLaw = std::variant<HertzNormal, RoughGwNormal>;
using RollingLaw = std::variant<NoRolling, SpringRolling>;

struct ContactModel {
  NormalLaw normal = HertzNormal{};
  RollingLaw rolling = NoRolling{};

  /// How far beyond touching [m] the normal law acts for a pair of roughness sigma [m].
  double reach(double roughness) const {
    return std::visit([roughness](const auto& law) { return law.reach(roughness); }, normal);
  }
  bool has_rolling() const { return std::holds_alternative<SpringRolling>(rolling); }
};

/// The registration table of normal laws: their names, as studies and the command line use them.
const std::vector<std::string>& normal_law_names();

/// The contact model for a normal law named in `normal_law_names()` (InputError naming `field`
/// otherwise), the rough-gw coefficient source, and optional rolling resistance.
ContactModel make_contact_model(const std::string& normal, RoughCoefficients coefficients, bool rolling,
                                const std::string& field);

}  // namespace sdem
