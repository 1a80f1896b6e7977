#pragma once
/// The stochastic normal law of Zhao, Feng, Wang & Wang (2018), eq. 43 with Tables 1-3: a curve
/// fit of the modified Greenwood-Williamson model of two rough spheres. It acts from a gap of
/// 3 sigma. docs/PHYSICS.md, "Normal law: rough-gw", gives the continuity treatment; the
/// coefficient sources are in rough_gw_sources.hpp.
#include "engine/contact/hertz.hpp"
#include "engine/contact/normal.hpp"
#include "engine/contact/rough_gw_sources.hpp"
#include "engine/core/simd.hpp"

#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <type_traits>

namespace sdem {

struct RoughGwNormal {
  using Params = RoughGwParams;
  static constexpr std::string_view kName = "rough-gw";
  static constexpr bool kUsesRoughness = true;
  static constexpr int kPairTerms = 2;                ///< its per-pair terms, by name:
  static constexpr int kInvRoughness = 0;             ///< 1 / sigma [1/m]
  static constexpr int kSigmaStiffness = 1;           ///< 4/3 E* sqrt(R* sigma) [N/m], dP_H(sigma)/d alpha' / sigma
  static constexpr double kReachSigmas = kGapSigmas;  ///< interaction starts at a gap of 3 sigma (eq. 43)

  /// Validates the parameters (InputError naming `where`/field) and builds the coefficients.
  explicit RoughGwNormal(const Params& p = {}, const std::string& where = "contact")
      : params_(p), source_(make_rough_source(p, where)) {}

  const Params& params() const noexcept { return params_; }
  /// InputError naming `where`/field and the fix.
  static void validate(const Params& p, const std::string& where) { sdem::validate(p, where); }

  template <class T>
  T reach(const T& roughness) const noexcept {
    return kReachSigmas * roughness;
  }

  /// mu of a contact [-]: eq. 18, mu = 8/3 sigma N sqrt(2 R* beta), when the asperity statistics
  /// are given, else the law's one mu.
  template <class T>
  T pair_mu(const T& sigma, const T& reff) const noexcept {
    if (params_.per_contact_mu())
      return 8.0 / 3.0 * sigma * params_.asperity_density * vsqrt(2.0 * reff * params_.asperity_radius);
    return constant<T>(params_.mu);
  }

  /// Refuses a rough pair whose eq. 18 mu lies outside the source's range (InputError with the fix).
  void check_pair(const PairGeometry& g) const;

  /// 1 / sigma and 4/3 E* sqrt(R* sigma), the terms of cases II and III that depend only on the
  /// pair (sigma = 1 m for a smooth pair, whose terms are unused).
  static std::array<double, kMaxPairTerms> pair_terms(const PairGeometry& g) noexcept {
    const double s = g.roughness > 0.0 ? g.roughness : 1.0;
    std::array<double, kMaxPairTerms> terms{};
    terms[kInvRoughness] = 1.0 / s;
    terms[kSigmaStiffness] = 4.0 / 3.0 * g.effective_modulus * std::sqrt(g.effective_radius * s);
    return terms;
  }

  /// Eq. 43 with the continuity treatment. sigma = 0: exactly the Hertz law.
  template <class T>
  SDEM_ALWAYS_INLINE NormalResultT<T> evaluate(const NormalKinematicsT<T>& k) const noexcept {
    // One evaluator per kind of source (RoughSource); all lanes at once where the arithmetic
    // allows it, else one lane at a time through the scalar evaluator (the same bits). Inlined
    // into the pair loop (GCC would not at 8 lanes: its vectors then went through memory); the
    // lane-by-lane path stays out of line.
    using Kind = RoughSource::Kind;
    switch (source_.kind) {
      case Kind::polynomials:  // table or closed-form, one mu
        return evaluate_with(*source_.fixed, k);
      case Kind::polynomial_grid:  // table or closed-form, mu per contact (eq. 18)
        if constexpr (std::is_same_v<T, double>)
          return evaluate_grid(k);
        else
          return by_lane(k);
      case Kind::gw_curve:  // gw-solver, one mu
        if constexpr (std::is_same_v<T, double>)
          return evaluate_gw(k);
        else
          return k.all_rough ? evaluate_gw_vector(k) : by_lane(k);
      case Kind::gw_blend:  // gw-solver, mu per contact
        if constexpr (std::is_same_v<T, double>)
          return evaluate_gw(k);
        else
          return by_lane(k);
    }
    __builtin_unreachable();  // every Kind is handled above
  }

  /// Calls f with the law as the pair loop should run it: for one mu (the polynomials, or the
  /// gw-solver curve when every pair is rough) a view whose `evaluate` has no switch on the
  /// source, else this law. The other sources' lane-by-lane paths are calls, and around a call
  /// on any path GCC kept many of the loop's vectors in memory on every path (221 stack accesses
  /// per vector of the 8-lane kernel before, 21 after: docs/notes/performance-journal.md). The same
  /// arithmetic, the same bits.
  template <class F>
  void for_pair_loop(bool all_rough, F&& f) const {
    if (source_.kind == RoughSource::Kind::polynomials)
      f(FixedPolynomials{&*source_.fixed});
    else if (source_.kind == RoughSource::Kind::gw_curve && all_rough)
      f(RoughCurve{this});
    else
      f(*this);
  }

  /// Eq. 43 for a contact whose mu comes from eq. 18: the nearest precomputed polynomials.
  NormalResult evaluate_grid(const NormalKinematics& k) const noexcept {
    return evaluate_with(source_.polynomials_for(pair_mu(k.roughness, k.effective_radius)), k);
  }

  /// Eq. 43 for one set of polynomials.
  template <class T>
  static NormalResultT<T> evaluate_with(const RoughPolynomials& c, const NormalKinematicsT<T>& k) noexcept;

  /// Eq. 43 with P* from the gw-solver table (scalar; sigma = 0: the Hertz law, as above).
  NormalResult evaluate_gw(const NormalKinematics& k) const noexcept;

  /// The same for four rough contacts and one mu: the table's interpolation in vector form (the
  /// scalar path runs the same template, so the same bits).
  SDEM_ALWAYS_INLINE NormalResultT<simd::Real> evaluate_gw_vector(
      const NormalKinematicsT<simd::Real>& k) const noexcept {
    using T = simd::Real;
    const T ap = k.overlap * k.terms[kInvRoughness];
    T f, slope;
    gw::detail::interpolate(source_.gw_view, ap, f, slope);
    const auto in_reach = ap > -kReachSigmas;
    const T zero = constant<T>(0.0);
    const T stiffness = select(in_reach, k.terms[kSigmaStiffness] * slope, zero);
    const T regime = select(ap >= 1.0, constant<T>(1.0), select(ap > 0.0, constant<T>(2.0), constant<T>(3.0)));
    return {select(in_reach, k.terms[kSigmaStiffness] * k.roughness * f, zero), stiffness,
            stiffness * k.half_compliance, select(in_reach, regime, zero)};
  }

 private:
  /// The lanes one at a time through the scalar path.
  [[gnu::noinline]] NormalResultT<simd::Real> by_lane(const NormalKinematicsT<simd::Real>& k) const noexcept {
    NormalResultT<simd::Real> out;
    for (int i = 0; i < simd::kLanes; ++i) {
      const NormalResult r = evaluate(NormalKinematics{k.overlap[i],
                                                       k.effective_radius[i],
                                                       k.effective_modulus[i],
                                                       k.half_compliance[i],
                                                       k.roughness[i],
                                                       {k.terms[0][i], k.terms[1][i]},
                                                       k.all_rough});
      out.force[i] = r.force;
      out.stiffness[i] = r.stiffness;
      out.contact_radius[i] = r.contact_radius;
      out.regime[i] = r.regime;
    }
    return out;
  }

  // The views of for_pair_loop: what the pair loop needs of a law (NormalLawType's reach,
  // evaluate, kUsesRoughness, kPairTerms).
  struct View {
    static constexpr bool kUsesRoughness = true;
    static constexpr int kPairTerms = RoughGwNormal::kPairTerms;
    template <class T>
    T reach(const T& roughness) const noexcept {
      return kReachSigmas * roughness;
    }
  };
  struct FixedPolynomials : View {  // table or closed-form, one mu
    const RoughPolynomials* polynomials;
    explicit FixedPolynomials(const RoughPolynomials* p) : polynomials(p) {}
    template <class T>
    SDEM_ALWAYS_INLINE NormalResultT<T> evaluate(const NormalKinematicsT<T>& k) const noexcept {
      return evaluate_with(*polynomials, k);
    }
  };
  struct RoughCurve : View {  // gw-solver, one mu, every pair rough
    const RoughGwNormal* law;
    explicit RoughCurve(const RoughGwNormal* l) : law(l) {}
    template <class T>
    SDEM_ALWAYS_INLINE NormalResultT<T> evaluate(const NormalKinematicsT<T>& k) const noexcept {
      if constexpr (std::is_same_v<T, double>)
        return law->evaluate_gw(k);
      else
        return law->evaluate_gw_vector(k);
    }
  };

  Params params_;
  RoughSource source_;
};

static_assert(NormalLawType<RoughGwNormal>);

template <class T>
SDEM_ALWAYS_INLINE NormalResultT<T> RoughGwNormal::evaluate_with(const RoughPolynomials& c,
                                                                 const NormalKinematicsT<T>& k) noexcept {
  const T zero = constant<T>(0.0), one = constant<T>(1.0);
  const T sigma = k.roughness, delta = k.overlap, r = k.effective_radius;
  const T e43 = 4.0 / 3.0 * k.effective_modulus;  // P_H(x) = 4/3 E* sqrt(R*) x^(3/2), eq. 28
  const auto rough = sigma > 0.0;
  const auto touching = delta > 0.0;

  // Hertz (sigma = 0): HertzNormal's own evaluation. Skipped when every lane is rough (the
  // common case in a rough study).
  NormalResultT<T> hertz{zero, zero, zero, zero};
  // (No scan of the lanes: reading vector lanes one by one, even on a branch not taken, makes
  // the compiler keep the vectors in memory.)
  bool any_smooth;
  if constexpr (std::is_same_v<T, double>)
    any_smooth = !rough;
  else
    any_smooth = !k.all_rough;  // known from the pair list
  if (any_smooth) hertz = HertzNormal::evaluate(k);

  const T s = any_smooth ? select(rough, sigma, one) : sigma;  // avoids 0/0 in smooth lanes
  // Pair terms (pair_terms): 1 / sigma and 4/3 E* sqrt(R* sigma).
  const T inv_s = k.terms[kInvRoughness], dph = k.terms[kSigmaStiffness];
  // Case I, delta >= sigma: P = P_H(delta) P11*(alpha), alpha = sigma / delta (eq. 38).
  const auto case1 = delta >= s;
  const T ap = delta * inv_s;  // alpha' = delta / sigma
  const auto in_reach = ap > -kGapSigmas;
  // Each case's arithmetic runs only when some lane is in it: the skipped values are ones no
  // select below would take, so the bits are the same whichever lanes a vector holds (the pair
  // list is ordered by case within blocks at each rebuild, so that most vectors hold one case).
  T force = zero, stiff = zero;
  const T ph_sigma = dph * s;
  if (any(touching & (delta < s))) {  // some lane in case II
    // Case II: P = P_H(sigma) P12*(alpha'), alpha' = delta / sigma (eq. 41);
    // dP/d(delta) = 4/3 E* sqrt(R* sigma) dP12*/d alpha'. Horner form, one fused multiply-add
    // (fmadd) per step, here and in cases I and III.
    const T d0 = constant<T>(c.d0), d1 = constant<T>(c.d1), d2 = constant<T>(c.d2);
    force = ph_sigma * fmadd(ap, fmadd(ap, d2, d1), d0);
    stiff = dph * fmadd(2.0 * ap, d2, d1);
  }
  if (any(in_reach & !touching)) {  // some lane in case III
    // Case III: P = P_H(sigma) P13*(alpha') (eq. 42), with the floor and the monotone envelope.
    const T e0 = constant<T>(c.e0), e1 = constant<T>(c.e1), e2 = constant<T>(c.e2), e3 = constant<T>(c.e3),
            e4 = constant<T>(c.e4);
    const T two_e2 = constant<T>(c.two_e2), three_e3 = constant<T>(c.three_e3), four_e4 = constant<T>(c.four_e4);
    const T u = ap * (-1.0 / kGapSigmas);  // (alpha' / -3), 1 at alpha' = -3
    static_assert(kFloorPower == 16, "u15 and u16 below are the powers kFloorPower - 1 and kFloorPower");
    const T u2 = u * u, u4 = u2 * u2, u8 = u4 * u4, u15 = u8 * u4 * u2 * u, u16 = u8 * u8;
    const T p13_raw = fmadd(ap, fmadd(ap, fmadd(ap, fmadd(ap, e4, e3), e2), e1), e0);
    const T dp13_raw = fmadd(ap, fmadd(ap, fmadd(ap, four_e4, three_e3), two_e2), e1);
    const T p13_corr = fmadd(constant<T>(c.minus_floor), u16, p13_raw);
    // floor_slope = case3_floor kFloorPower / kGapSigmas
    const T dp13_corr = fmadd(constant<T>(c.floor_slope), u15, dp13_raw);
    T p13 = p13_corr, dp13 = dp13_corr;
    if (c.flats > 0) {  // the same for every contact of the law: no dips, no selects
      const auto flat0 = (ap >= c.flat_from[0]) & (ap <= c.flat_to[0]);
      const auto flat1 = (ap >= c.flat_from[1]) & (ap <= c.flat_to[1]);
      p13 = select(flat0, constant<T>(c.flat_value[0]), select(flat1, constant<T>(c.flat_value[1]), p13_corr));
      dp13 = select(flat0 | flat1, zero, dp13_corr);
    }
    force = select(touching, force, ph_sigma * p13);
    stiff = select(touching, stiff, dph * dp13);
  }
  if (any(case1)) {
    const T d1 = select(case1, delta, s);
    const T alpha = s / d1;
    const T c1 = constant<T>(c.c1), c2 = constant<T>(c.c2), c3_jump = constant<T>(c.c3_jump),
            two_c2 = constant<T>(c.two_c2), three_c3_jump = constant<T>(c.three_c3_jump);
    // (c3_jump = c3 + case1_jump, two_c2 = 2 c2 and the other scalar terms here are computed
    // once per set of polynomials, RoughPolynomials: no per-vector work.)
    const T p11 = fmadd(alpha, fmadd(alpha, fmadd(alpha, c3_jump, c2), c1), one);
    const T dp11 = fmadd(alpha, fmadd(alpha, three_c3_jump, two_c2), c1);
    const T a1 = vsqrt(r * d1);  // sqrt(R* delta)
    const T force1 = e43 * d1 * a1 * p11;
    // dP/d(delta) = 4/3 E* sqrt(R* delta) (3/2 P11* - alpha dP11*/d alpha)
    const T stiff1 = e43 * a1 * fmadd(-alpha, dp11, 1.5 * p11);
    force = select(case1, force1, force);
    stiff = select(case1, stiff1, stiff);
  }
  force = select(in_reach, vmax(force, zero), zero);
  stiff = select(in_reach, vmax(stiff, zero), zero);
  const T regime_rough =
      select(in_reach, select(case1, one, select(touching, constant<T>(2.0), constant<T>(3.0))), zero);

  // Radius of the Hertz contact with the same normal stiffness (k = 2 E* a): Mindlin's k_t = 8 G* a
  // then keeps the Hertz ratio k_t / k_n = 4 G* / E*, which also holds asperity by asperity.
  // k.half_compliance = 0.5 / E*. Every lane rough: the selects below would take these.
  if (!any_smooth) return {force, stiff, stiff * k.half_compliance, regime_rough};
  const T out_force = select(rough, force, hertz.force);
  const T out_stiff = select(rough, stiff, hertz.stiffness);
  const T a_rough = out_stiff * k.half_compliance;
  return {out_force, out_stiff, select(rough, a_rough, hertz.contact_radius),
          select(rough, regime_rough, hertz.regime)};
}

}  // namespace sdem
