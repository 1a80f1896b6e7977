#pragma once
/// The coefficients of the rough-surface normal law (eq. 43) behind one interface: the paper's
/// Tables 1-3 (interpolated in ln mu), the closed-form fits under them (case III b3 refitted), or
/// sdem's own solution of the modified Greenwood-Williamson model (engine/gw/default_table.csv).
/// A RoughSource is built once from the law's parameters and only read afterwards.
#include "engine/core/parameter.hpp"
#include "engine/gw/table.hpp"

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sdem {

/// Where the polynomial coefficients b_i(mu) come from.
enum class RoughCoefficients {
  table,        ///< Tables 1-3 at the seven mu nodes, linear in ln mu between nodes (default)
  closed_form,  ///< the fits under Tables 1-3, case III b3 refitted (the printed one is wrong)
  gw_solver,    ///< sdem's own solution of the modified G-W model (engine/gw/default_table.csv), any mu in its range
};

/// Eq. 43 acts from a gap of kGapSigmas sigma: case III spans alpha' in (-kGapSigmas, 0].
inline constexpr double kGapSigmas = 3.0;
/// P13*(-3) is removed with the weight (alpha' / -3)^kFloorPower (docs/PHYSICS.md, "Normal law: rough-gw").
inline constexpr int kFloorPower = 16;

/// The names of the sources, in the order of the enum.
inline constexpr std::array<std::string_view, 3> kRoughCoefficientNames = {"table", "closed-form", "gw-solver"};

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
  int flats;  ///< how many of the intervals are not empty (0, 1 or 2; the first ones)
  // Scalar terms of the force loop's evaluation, computed once here instead of per vector (the
  // same expressions, the same bits): c3 + case1_jump, 2 c2, 2 e2, 3 e3, the floor's slope
  // factor case3_floor kFloorPower / kGapSigmas, 3 c3_jump, 4 e4 and -case3_floor.
  double c3_jump, two_c2, two_e2, three_e3, floor_slope, three_c3_jump, four_e4, minus_floor;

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

/// The parameters of the rough-gw law (studies: the keys of "contact", docs/STUDY.md).
struct RoughGwParams {
  double mu = 10.0;               ///< roughness parameter of eq. 18 [-], one for every contact
  double asperity_density = 0.0;  ///< N of eq. 18 [1/m^2]; > 0 with asperity_radius: mu per contact
  double asperity_radius = 0.0;   ///< beta of eq. 18 [m]
  RoughCoefficients coefficients = RoughCoefficients::table;
  bool per_contact_mu() const noexcept { return asperity_density > 0.0; }

  /// Each parameter by name, as studies spell them under "contact" (engine/core/parameter.hpp).
  /// mu's range depends on the coefficient source: validate() checks it.
  template <class Self, class V>
  static void for_each_parameter(Self& p, V&& v) {
    v.number("mu", p.mu, "-", Bound::any(),
             "roughness parameter of eq. 18, one for every contact: [1, 50] for `table` and `closed-form`, "
             "[0.5, 100] for `gw-solver`");
    v.number("asperity_density", p.asperity_density, "1/m^2", Bound::at_least(0.0),
             "N of eq. 18: with `asperity_radius`, mu per contact from eq. 18 (then `mu` is unused)");
    v.number("asperity_radius", p.asperity_radius, "m", Bound::at_least(0.0),
             "beta of eq. 18, given together with `asperity_density`");
    v.choice("coefficients", p.coefficients, kRoughCoefficientNames,
             "`table` (Tables 1-3), `closed-form` (their fits), `gw-solver` (sdem's own G-W solution, any mu in "
             "[0.5, 100]; docs/PHYSICS.md)");
  }
  friend bool operator==(const RoughGwParams&, const RoughGwParams&) = default;
};

/// The mu range where a coefficient source holds: [1, 50] for the paper's, the shipped table's
/// range for gw-solver.
double mu_min(RoughCoefficients source);
double mu_max(RoughCoefficients source);

/// Validates the parameters (InputError naming `where`/field and the fix).
void validate(const RoughGwParams& p, const std::string& where);

/// The coefficient data the law reads per contact, derived once from its parameters.
struct RoughSource {
  static constexpr int kMuGrid = 1025;  ///< log-spaced mu nodes of the eq. 18 polynomial grid

  /// Which of the members below hold the coefficients.
  enum class Kind {
    polynomials,      ///< `fixed`
    polynomial_grid,  ///< `grid`
    gw_curve,         ///< `gw_table`, `gw_curve`, `gw_view`
    gw_blend,         ///< `gw_table`: the curves of each contact's mu blended
  };
  Kind kind = Kind::polynomials;

  std::optional<RoughPolynomials> fixed;                      ///< table / closed-form, one mu for every contact
  std::shared_ptr<const std::vector<RoughPolynomials>> grid;  ///< table / closed-form, eq. 18
  const gw::Table* gw_table = nullptr;                        ///< gw-solver (static lifetime)
  std::shared_ptr<const gw::Table::Curve> gw_curve;           ///< gw-solver with one mu: its curve
  gw::detail::CurveView gw_view{};                            ///< gw_curve's arrays (they do not move)

  /// Polynomials for a contact whose mu comes from eq. 18: the nearest of kMuGrid log-spaced
  /// precomputed sets (|d ln mu| <= ln(50) / (2 (kMuGrid - 1)) = 0.19 %).
  const RoughPolynomials& polynomials_for(double mu) const noexcept;
};

/// Builds the source for validated parameters.
RoughSource make_rough_source(const RoughGwParams& p, const std::string& where);

}  // namespace sdem
