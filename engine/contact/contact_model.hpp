#pragma once
/// The contact model assembled from parts. Dispatch happens once per force loop (std::visit
/// around a templated kernel), never per contact. To add a law see docs/PHYSICS.md, "Adding a
/// contact law".
#include "engine/contact/hertz.hpp"
#include "engine/contact/rolling.hpp"
#include "engine/contact/rough_gw.hpp"
#include "engine/contact/tangential.hpp"

#include <variant>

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

}  // namespace sdem
