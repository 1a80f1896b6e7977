#include "engine/contact/rough_gw.hpp"

#include "engine/core/error.hpp"

#include <cmath>

namespace sdem {

NormalResult RoughGwNormal::evaluate_gw(const NormalKinematics& k) const noexcept {
  const double sigma = k.roughness, delta = k.overlap;
  if (!(sigma > 0.0)) return HertzNormal::evaluate(k);  // smooth pair: the Hertz law
  const double ap = delta * k.terms[kInvRoughness];
  if (!(ap > -kReachSigmas)) return {0.0, 0.0, 0.0, 0.0};  // eq. 43: no force beyond a gap of 3 sigma
  const gw::Table& t = *source_.gw_table;
  const gw::Table::Value v = source_.gw_curve ? t.evaluate(ap, *source_.gw_curve)
                                              : t.evaluate(ap, t.blend(pair_mu(sigma, k.effective_radius)));
  // P = P_H(sigma) f(alpha') (eq. 20), dP/d delta = 4/3 E* sqrt(R* sigma) df/d alpha'.
  const double dph = k.terms[kSigmaStiffness];
  const double stiffness = dph * v.slope;
  const double regime = ap >= 1.0 ? 1.0 : (ap > 0.0 ? 2.0 : 3.0);
  return {dph * sigma * v.force, stiffness, stiffness * k.half_compliance, regime};
}

void RoughGwNormal::check_pair(const PairGeometry& g) const {
  if (!params_.per_contact_mu() || !(g.roughness > 0.0)) return;
  const double mu = pair_mu(g.roughness, g.effective_radius);
  const double lo = mu_min(params_.coefficients), hi = mu_max(params_.coefficients);
  if (!(mu >= lo && mu <= hi)) {
    throw InputError("contact: eq. 18 gives mu = " + to_text(mu) + " for a contact with sigma = " +
                     to_text(g.roughness) + " m and R* = " + to_text(g.effective_radius) + " m, outside [" +
                     to_text(lo) + ", " + to_text(hi) + "] where the " + std::string(to_string(params_.coefficients)) +
                     " coefficients hold; change asperity_density or asperity_radius (or give mu instead)");
  }
}

}  // namespace sdem
