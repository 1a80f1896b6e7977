#pragma once
/// The stochastic normal law of Zhao, Feng, Wang & Wang (2018), eq. 43 with Tables 1-3: a curve
/// fit of the modified Greenwood-Williamson model of two rough spheres. It acts from a gap of
/// 3 sigma. docs/PHYSICS.md, "Rough-surface normal law", gives the continuity treatment.
#include "engine/contact/normal.hpp"
#include "engine/core/material.hpp"
#include "engine/core/simd.hpp"
#include "engine/gw/table.hpp"

#include <cmath>
#include <memory>
#include <optional>
#include <vector>
#include <string>
#include <string_view>

namespace sdem {

/// Where the polynomial coefficients b_i(mu) come from.
enum class RoughCoefficients {
  table,        ///< Tables 1-3 at the seven mu nodes, linear in ln mu between nodes (default)
  closed_form,  ///< the fits under Tables 1-3, case III b3 refitted (the printed one is wrong)
  gw_solver,    ///< sdem's own solution of the modified G-W model (engine/gw/default_table.csv), any mu in its range
};

std::string_view to_string(RoughCoefficients c);
/// Parses "table", "closed-form" or "gw-solver"; InputError naming `field` otherwise.
RoughCoefficients parse_rough_coefficients(const std::string& s, const std::string& field);

/// Polynomial coefficients of the three cases for one mu, with the continuity treatment applied
/// (named fields: P11* = 1 + c1 a + c2 a^2 + c3 a^3, P12* = d0 + d1 a' + d2 a'^2,
/// P13* = e0 + e1 a' + ... + e4 a'^4, then corrections).
struct RoughPolynomials {
  double mu;  ///< [-]
  // Case I, eq. 38 (b0 = 1, eq. 40), in alpha = sigma / delta.
  double c1, c2, c3;
  // Case II, eq. 41, in alpha' = delta / sigma.
  double d0, d1, d2;
  // Case III, eq. 42, in alpha'.
  double e0, e1, e2, e3, e4;
  // Continuity treatment (docs/PHYSICS.md):
  double case1_jump;   ///< P12*(1) - P11*(1): added to P11* as jump * alpha^3
  double case3_floor;  ///< P13*(-3): removed from P13* as floor * (alpha'/-3)^16
  // Monotone envelope: P13* held constant on [flat_from[i], flat_to[i]] (a quartic rising from
  // -3 to 0 has at most two dips; an empty interval has from > to).
  double flat_from[2];
  double flat_to[2];
  double flat_value[2];

  /// The paper's polynomials as printed, without the continuity treatment (for tests).
  double raw_case1(double alpha) const noexcept;
  double raw_case2(double alpha_prime) const noexcept;
  double raw_case3(double alpha_prime) const noexcept;
  /// The law's P* (with the treatment): case I in alpha, cases II/III in alpha'.
  double case1(double alpha) const noexcept;
  double case2(double alpha_prime) const noexcept;
  double case3(double alpha_prime) const noexcept;
  /// P13* with the floor removed, before the monotone envelope.
  double corrected_case3(double alpha_prime) const noexcept;
};

/// Coefficients for mu in [1, 50] from the chosen source (InputError outside, naming `field`).
RoughPolynomials rough_polynomials(double mu, RoughCoefficients source, const std::string& field = "mu");

struct RoughGwNormal {
  static constexpr std::string_view kName = "rough-gw";
  static constexpr bool kUsesRoughness = true;
  static constexpr double kReachSigmas = 3.0;  ///< interaction starts at a gap of 3 sigma (eq. 43)

  RoughCoefficients source = RoughCoefficients::table;

  /// Binds the law to the materials: mu per pair (given, or eq. 18 from N and beta). Called by
  /// the simulation; validates mu and the coefficient source (InputError).
  void prepare(const PairTable& pairs);

  /// Binds one mu for every contact (InputError naming `field` if outside the source's range).
  void bind_mu(double mu, const std::string& field);

  /// The mu range where the coefficient source holds: [1, 50] for the paper's, the table's range
  /// for gw-solver.
  double mu_min() const;
  double mu_max() const;

  double reach(double roughness) const noexcept { return kReachSigmas * roughness; }
  template <class T>
  T reach_t(const T& roughness) const noexcept {
    return kReachSigmas * roughness;
  }
  /// Refuses a contact whose eq. 18 mu lies outside [1, 50] (InputError with the fix).
  void check_pair_mu(double mu, double sigma, double reff) const;

  /// mu of a contact, eq. 18 when asperity statistics are given, else the material's mu.
  template <class T>
  T pair_mu(const T& sigma, const T& reff) const noexcept {
    if (asperity_density_ > 0.0)
      return 8.0 / 3.0 * sigma * asperity_density_ * vsqrt(2.0 * reff * asperity_radius_);
    return constant<T>(fixed_ ? fixed_->mu : 0.0);
  }

  /// Eq. 43 with the continuity treatment. sigma = 0: exactly the Hertz law.
  template <class T>
  NormalResultT<T> evaluate(const NormalKinematicsT<T>& k) const noexcept {
    if (gw_table_) {  // gw-solver: the table's interpolant
      if constexpr (std::is_same_v<T, double>) {
        return evaluate_gw(k);
      } else {
        // One mu, rough pairs with cached terms: vectorised. Otherwise one lane at a time.
        if (gw_curve_ && k.all_rough && k.cached_terms) return evaluate_gw_vector(k);
        NormalResultT<T> out;
        for (int i = 0; i < simd::kLanes; ++i) {
          const NormalResult r = evaluate_gw(NormalKinematics{k.overlap[i], k.effective_radius[i],
                                                              k.effective_modulus[i], k.roughness[i], k.mu[i],
                                                              k.inv_roughness[i], k.sigma_stiffness[i],
                                                              k.cached_terms, k.all_rough});
          out.force[i] = r.force;
          out.stiffness[i] = r.stiffness;
          out.contact_radius[i] = r.contact_radius;
          out.regime[i] = r.regime;
        }
        return out;
      }
    }
    if constexpr (std::is_same_v<T, double>) {
      if (fixed_) return evaluate_with(*fixed_, k);
      return evaluate_with(polynomials_for(k.mu), k);
    } else {
      if (fixed_) return evaluate_with(*fixed_, k);
      // mu varies per contact (eq. 18): one lane at a time, same arithmetic as the scalar path.
      NormalResultT<T> out;
      for (int i = 0; i < simd::kLanes; ++i) {
        const NormalResult r = evaluate(NormalKinematics{k.overlap[i], k.effective_radius[i],
                                                         k.effective_modulus[i], k.roughness[i], k.mu[i]});
        out.force[i] = r.force;
        out.stiffness[i] = r.stiffness;
        out.contact_radius[i] = r.contact_radius;
        out.regime[i] = r.regime;
      }
      return out;
    }
  }

  /// The pair terms the force loop caches: 1 / sigma and 4/3 E* sqrt(R* sigma) (sigma = 1 m for a
  /// smooth pair, whose terms are unused).
  static void pair_terms(double sigma, double reff, double modulus, double& inv_sigma,
                         double& sigma_stiffness) noexcept {
    const double s = sigma > 0.0 ? sigma : 1.0;
    inv_sigma = 1.0 / s;
    sigma_stiffness = 4.0 / 3.0 * modulus * std::sqrt(reff * s);
  }

  /// Eq. 43 for one set of polynomials.
  template <class T>
  static NormalResultT<T> evaluate_with(const RoughPolynomials& c, const NormalKinematicsT<T>& k) noexcept;

  const std::optional<RoughPolynomials>& fixed() const noexcept { return fixed_; }

  /// Eq. 43 with P* from the gw-solver table (scalar; sigma = 0: the Hertz law, as above).
  NormalResult evaluate_gw(const NormalKinematics& k) const noexcept;

  /// The same for four rough contacts with cached pair terms and one mu: the table's
  /// interpolation in vector form (the scalar path runs the same template, so the same bits).
  NormalResultT<simd::Real> evaluate_gw_vector(const NormalKinematicsT<simd::Real>& k) const noexcept {
    using T = simd::Real;
    const T ap = k.overlap * k.inv_roughness;
    T f, slope;
    gw::detail::interpolate(gw_view_, ap, f, slope);
    const auto in_reach = ap > -3.0;
    const T zero = constant<T>(0.0);
    const T stiffness = select(in_reach, k.sigma_stiffness * slope, zero);
    const T regime = select(ap >= 1.0, constant<T>(1.0), select(ap > 0.0, constant<T>(2.0), constant<T>(3.0)));
    return {select(in_reach, k.sigma_stiffness * k.roughness * f, zero), stiffness,
            stiffness * (0.5 / k.effective_modulus), select(in_reach, regime, zero)};
  }

 private:
  /// Polynomials for a contact whose mu comes from eq. 18: the nearest of kMuGrid log-spaced
  /// precomputed sets (|d ln mu| <= ln(50) / (2 (kMuGrid - 1)) = 0.19 %).
  const RoughPolynomials& polynomials_for(double mu) const noexcept;
  void unbind() noexcept;  ///< forgets mu and everything derived from it

  static constexpr int kMuGrid = 1025;
  std::optional<RoughPolynomials> fixed_;  ///< one mu for every contact
  const gw::Table* gw_table_ = nullptr;    ///< gw-solver: the table (static lifetime)
  std::shared_ptr<const gw::Table::Curve> gw_curve_;  ///< gw-solver with one mu: its curve
  gw::detail::CurveView gw_view_{};                   ///< gw_curve_'s arrays (they do not move)
  std::shared_ptr<const std::vector<RoughPolynomials>> grid_;  ///< eq. 18: mu per contact
  double asperity_density_ = 0.0;         ///< N of eq. 18 [1/m^2]
  double asperity_radius_ = 0.0;          ///< beta of eq. 18 [m]
};

template <class T>
SDEM_ALWAYS_INLINE NormalResultT<T> RoughGwNormal::evaluate_with(const RoughPolynomials& c,
                                                                  const NormalKinematicsT<T>& k) noexcept {
  const T zero = constant<T>(0.0), one = constant<T>(1.0);
  const T sigma = k.roughness, delta = k.overlap, r = k.effective_radius;
  const T e43 = 4.0 / 3.0 * k.effective_modulus;  // P_H(x) = 4/3 E* sqrt(R*) x^(3/2), eq. 28
  const auto rough = sigma > 0.0;
  const auto touching = delta > 0.0;

  // Hertz (sigma = 0): the same expressions as HertzNormal, bit for bit. Skipped when every
  // lane is rough (the common case in a rough study).
  T hertz_force = zero, hertz_stiffness = zero, ah = zero;
  // (No scan of the lanes: reading vector lanes one by one, even on a branch not taken, makes
  // the compiler keep the vectors in memory.)
  bool any_smooth;
  if constexpr (std::is_same_v<T, double>) any_smooth = !rough;
  else any_smooth = !k.all_rough;  // known from the pair list
  if (any_smooth) {
    const T dh = select(touching, delta, zero);
    ah = vsqrt(r * dh);
    hertz_force = 4.0 / 3.0 * k.effective_modulus * ah * dh;
    hertz_stiffness = 2.0 * k.effective_modulus * ah;
  }

  const T s = select(rough, sigma, one);  // avoids 0/0 in smooth lanes
  // Pair terms: cached by the force loop, computed here otherwise (same expressions, same bits).
  T inv_s = k.inv_roughness, dph = k.sigma_stiffness;
  if (!k.cached_terms) {
    inv_s = one / s;
    dph = e43 * vsqrt(r * s);
  }
  // Case I, delta >= sigma: P = P_H(delta) P11*(alpha), alpha = sigma / delta (eq. 38).
  const auto case1 = delta >= s;
  const T d1 = select(case1, delta, s);
  const T alpha = s / d1;
  const T p11 = 1.0 + alpha * (c.c1 + alpha * (c.c2 + alpha * (c.c3 + c.case1_jump)));
  const T dp11 = c.c1 + alpha * (2.0 * c.c2 + alpha * 3.0 * (c.c3 + c.case1_jump));
  const T a1 = vsqrt(r * d1);  // sqrt(R* delta)
  const T force1 = e43 * d1 * a1 * p11;
  // dP/d(delta) = 4/3 E* sqrt(R* delta) (3/2 P11* - alpha dP11*/d alpha)
  const T stiff1 = e43 * a1 * (1.5 * p11 - alpha * dp11);

  // Cases II and III: P = P_H(sigma) P1j*(alpha'), alpha' = delta / sigma (eqs. 41, 42);
  // dP/d(delta) = 4/3 E* sqrt(R* sigma) dP1j*/d alpha'.
  const T ap = delta * inv_s;
  const T ph_sigma = dph * s;
  const T p12 = c.d0 + ap * (c.d1 + ap * c.d2);
  const T dp12 = c.d1 + 2.0 * ap * c.d2;
  const T u = ap * (-1.0 / 3.0);  // (alpha' / -3), 1 at alpha' = -3
  const T u2 = u * u, u4 = u2 * u2, u8 = u4 * u4, u15 = u8 * u4 * u2 * u, u16 = u8 * u8;
  const T p13_raw = c.e0 + ap * (c.e1 + ap * (c.e2 + ap * (c.e3 + ap * c.e4)));
  const T dp13_raw = c.e1 + ap * (2.0 * c.e2 + ap * (3.0 * c.e3 + ap * 4.0 * c.e4));
  const T p13_corr = p13_raw - c.case3_floor * u16;
  const T dp13_corr = dp13_raw + c.case3_floor * 16.0 / 3.0 * u15;
  const auto flat0 = (ap >= c.flat_from[0]) & (ap <= c.flat_to[0]);
  const auto flat1 = (ap >= c.flat_from[1]) & (ap <= c.flat_to[1]);
  const T p13 = select(flat0, constant<T>(c.flat_value[0]),
                       select(flat1, constant<T>(c.flat_value[1]), p13_corr));
  const T dp13 = select(flat0 | flat1, zero, dp13_corr);
  const auto in_reach = ap > -3.0;

  T force = select(touching, ph_sigma * p12, ph_sigma * p13);
  T stiff = select(touching, dph * dp12, dph * dp13);
  force = select(case1, force1, force);
  stiff = select(case1, stiff1, stiff);
  force = select(in_reach, vmax(force, zero), zero);
  stiff = select(in_reach, vmax(stiff, zero), zero);
  const T regime_rough =
      select(in_reach, select(case1, one, select(touching, constant<T>(2.0), constant<T>(3.0))), zero);

  const T out_force = select(rough, force, hertz_force);
  const T out_stiff = select(rough, stiff, hertz_stiffness);
  // Radius of the Hertz contact with the same normal stiffness (k = 2 E* a): Mindlin's k_t = 8 G* a
  // then keeps the Hertz ratio k_t / k_n = 4 G* / E*, which also holds asperity by asperity.
  const T a_rough = out_stiff * (0.5 / k.effective_modulus);
  return {out_force, out_stiff, select(rough, a_rough, ah),
          select(rough, regime_rough, select(touching, one, zero))};
}

}  // namespace sdem
