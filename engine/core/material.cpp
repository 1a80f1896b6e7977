#include "engine/core/material.hpp"

#include "engine/contact/damping.hpp"
#include "engine/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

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
  if (!(m.restitution > 0.0 && m.restitution <= 1.0))
    fail("restitution", "must be in (0, 1]", m.restitution);
  if (!(m.rolling_friction >= 0.0) || !std::isfinite(m.rolling_friction))
    fail("rolling_friction", "must be >= 0", m.rolling_friction);
  if (!(m.gw_mu > 0.0) || !std::isfinite(m.gw_mu)) fail("gw_mu", "must be > 0", m.gw_mu);
  if (!(m.asperity_density >= 0.0)) fail("asperity_density", "must be >= 0 1/m^2", m.asperity_density);
  if (!(m.asperity_radius >= 0.0)) fail("asperity_radius", "must be >= 0 m", m.asperity_radius);
  if ((m.asperity_density > 0.0) != (m.asperity_radius > 0.0))
    fail("asperity_radius", "asperity_density and asperity_radius must be given together",
         m.asperity_radius);
}

PairProperties combine(const Material& a, const Material& b) {
  PairProperties p;
  p.effective_modulus = 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                               (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
  p.effective_shear_modulus =
      1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
             2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
  p.friction = std::min(a.friction, b.friction);
  p.rolling_friction = std::min(a.rolling_friction, b.rolling_friction);
  p.restitution = std::sqrt(a.restitution * b.restitution);
  p.damping_ratio = damping_ratio_from_restitution(p.restitution);
  p.gw_mu = 0.5 * (a.gw_mu + b.gw_mu);
  p.asperity_density = 0.5 * (a.asperity_density + b.asperity_density);
  p.asperity_radius = 0.5 * (a.asperity_radius + b.asperity_radius);
  return p;
}

PairTable::PairTable(const std::vector<Material>& materials)
    : count_(static_cast<unsigned>(materials.size())), table_(materials.size() * materials.size()) {
  for (unsigned i = 0; i < count_; ++i) {
    for (unsigned j = 0; j < count_; ++j) {
      table_[i * count_ + j] = (j < i) ? table_[j * count_ + i] : combine(materials[i], materials[j]);
    }
  }
}

}  // namespace sdem
