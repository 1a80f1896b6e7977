#include "engine/core/material.hpp"

#include "engine/core/error.hpp"

#include <cmath>

namespace sdem {

void validate(const Material& m, const std::string& where) {
  auto fail = [&](const std::string& field, const std::string& rule, double got) {
    throw InputError(where + "/" + field + ": " + rule + " (got " + to_text(got) + ")");
  };
  if (!(m.density > 0.0) || !std::isfinite(m.density)) fail("density", "must be > 0 kg/m^3", m.density);
  if (!(m.youngs_modulus > 0.0) || !std::isfinite(m.youngs_modulus))
    fail("youngs_modulus", "must be > 0 Pa", m.youngs_modulus);
  if (!(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5))
    fail("poisson_ratio", "must be in (-1, 0.5)", m.poisson_ratio);
  if (!(m.friction >= 0.0) || !std::isfinite(m.friction)) fail("friction", "must be >= 0", m.friction);
  if (!(m.restitution > 0.0 && m.restitution <= 1.0)) fail("restitution", "must be in (0, 1]", m.restitution);
  if (!(m.rolling_friction >= 0.0) || !std::isfinite(m.rolling_friction))
    fail("rolling_friction", "must be >= 0", m.rolling_friction);
}

}  // namespace sdem
