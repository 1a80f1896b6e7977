#include "engine/contact/pair_mixing.hpp"

#include "engine/contact/damping.hpp"

#include <algorithm>
#include <cmath>

namespace sdem {

PairProperties combine(const Material& a, const Material& b) {
  PairProperties p;
  p.effective_modulus = 1.0 / ((1.0 - a.poisson_ratio * a.poisson_ratio) / a.youngs_modulus +
                               (1.0 - b.poisson_ratio * b.poisson_ratio) / b.youngs_modulus);
  p.effective_shear_modulus = 1.0 / (2.0 * (2.0 - a.poisson_ratio) * (1.0 + a.poisson_ratio) / a.youngs_modulus +
                                     2.0 * (2.0 - b.poisson_ratio) * (1.0 + b.poisson_ratio) / b.youngs_modulus);
  p.friction = std::min(a.friction, b.friction);
  p.rolling_friction = std::min(a.rolling_friction, b.rolling_friction);
  p.restitution = std::sqrt(a.restitution * b.restitution);
  p.damping_ratio = damping_ratio_from_restitution(p.restitution);
  p.half_compliance = 0.5 / p.effective_modulus;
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
