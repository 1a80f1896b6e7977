#include "engine/contact/rough_gw_sources.hpp"

#include "engine/core/error.hpp"

#include <array>
#include <cmath>

namespace sdem {
namespace {

// Tables 1-3 of the paper: coefficients of the fitted polynomials at the seven mu nodes.
struct Node {
  double mu;
  double c1, c2, c3;          // Table 1, case I (b1, b2, b3; b0 = 1)
  double d0, d1, d2;          // Table 2, case II (b0, b1, b2)
  double e0, e1, e2, e3, e4;  // Table 3, case III (b0 ... b4)
};

constexpr std::array<Node, 7> kTable{{
    {1.0, 0.6187, -0.0694, 0.0513, 0.3011, 0.7960, 0.5082, 0.3011, 0.4385, 0.2431, 0.0604, 0.0057},
    {2.0, 0.9078, -0.0220, 0.0593, 0.4989, 0.9877, 0.4630, 0.4989, 0.6638, 0.3227, 0.0665, 0.0047},
    {4.0, 1.2343, 0.0938, 0.0481, 0.7672, 1.2044, 0.4090, 0.7672, 0.8981, 0.3460, 0.0408, -0.0010},
    {10.0, 1.6938, 0.3399, 0.0085, 1.2141, 1.4986, 0.3339, 1.2141, 1.1507, 0.2440, -0.0498, -0.0161},
    {20.0, 2.0466, 0.5777, -0.0344, 1.6022, 1.7139, 0.2781, 1.6022, 1.2872, 0.1058, -0.1316, -0.0277},
    {35.0, 2.3291, 0.7919, -0.0745, 1.9357, 1.8810, 0.2342, 1.9357, 1.3770, 0.0012, -0.1810, -0.0333},
    {50.0, 2.5069, 0.9361, -0.1018, 2.1544, 1.9845, 0.2066, 2.1544, 1.4295, -0.0516, -0.1999, -0.0345},
}};

constexpr double kMuMin = 1.0, kMuMax = 50.0;

Node from_table(double mu) {
  std::size_t i = 0;
  while (i + 2 < kTable.size() && mu > kTable[i + 1].mu) ++i;
  const Node& a = kTable[i];
  const Node& b = kTable[i + 1];
  const double t = (std::log(mu) - std::log(a.mu)) / (std::log(b.mu) - std::log(a.mu));
  auto lerp = [t](double x, double y) { return t == 0.0 ? x : (t == 1.0 ? y : x + t * (y - x)); };
  return {mu,
          lerp(a.c1, b.c1),
          lerp(a.c2, b.c2),
          lerp(a.c3, b.c3),
          lerp(a.d0, b.d0),
          lerp(a.d1, b.d1),
          lerp(a.d2, b.d2),
          lerp(a.e0, b.e0),
          lerp(a.e1, b.e1),
          lerp(a.e2, b.e2),
          lerp(a.e3, b.e3),
          lerp(a.e4, b.e4)};
}

// The fits printed under Tables 1-3, except case III's b3: the printed
// b3 = -0.2347/mu - 0.1473 ln mu + 0.226 does not reproduce Table 3 (P13*(-3) would be 1.8-4.2
// instead of ~0); replaced by the least-squares refit of the same form to the seven tabulated
// values, b3 = -0.1639/mu - 0.1116 ln mu + 0.2260 (docs/PHYSICS.md, "Normal law: rough-gw").
Node from_closed_form(double mu) {
  const double l = std::log(mu);
  Node n{};
  n.mu = mu;
  n.c1 = 0.3484 * l + 0.6066 * std::pow(mu, 0.1642);
  n.c2 = 0.3176 * std::pow(mu, 0.3782) - 0.4135;
  n.c3 = -0.07454 / mu - 0.1737 * std::pow(mu, 0.2134) + 0.2992;
  n.d0 = 0.2284 * l + 0.2768 * std::pow(mu, 0.3913);
  n.d1 = 0.2688 * l + 0.7873 * std::pow(mu, 0.04508);
  n.d2 = -0.0778 * l + 0.5132 * std::pow(mu, -0.0008);
  n.e0 = n.d0;
  n.e1 = -0.2862 / mu + 0.191 * l + 0.7095;
  n.e2 = -0.5037 / mu - 0.2005 * l + 0.7384;
  n.e3 = -0.1639 / mu - 0.1116 * l + 0.2260;  // refit (erratum), see above
  n.e4 = -0.0338 / mu - 0.0245 * l + 0.0005 * mu + 0.0387;
  return n;
}

}  // namespace

std::string_view to_string(RoughCoefficients c) {
  switch (c) {
    case RoughCoefficients::table:
      return "table";
    case RoughCoefficients::closed_form:
      return "closed-form";
    case RoughCoefficients::gw_solver:
      return "gw-solver";
  }
  return "table";
}

RoughCoefficients parse_rough_coefficients(const std::string& s, const std::string& field) {
  if (s == "table") return RoughCoefficients::table;
  if (s == "closed-form") return RoughCoefficients::closed_form;
  if (s == "gw-solver") return RoughCoefficients::gw_solver;
  throw InputError(field + ": unknown coefficient source '" + s + "'; use table, closed-form or gw-solver");
}

double RoughPolynomials::raw_case1(double a) const noexcept { return 1.0 + a * (c1 + a * (c2 + a * c3)); }
double RoughPolynomials::raw_case2(double a) const noexcept { return d0 + a * (d1 + a * d2); }
double RoughPolynomials::raw_case3(double a) const noexcept { return e0 + a * (e1 + a * (e2 + a * (e3 + a * e4))); }
double RoughPolynomials::case1(double a) const noexcept { return 1.0 + a * (c1 + a * (c2 + a * (c3 + case1_jump))); }
double RoughPolynomials::case2(double a) const noexcept { return raw_case2(a); }
double RoughPolynomials::case3(double a) const noexcept {
  for (int i = 0; i < 2; ++i) {
    if (a >= flat_from[i] && a <= flat_to[i]) return flat_value[i];
  }
  return corrected_case3(a);
}
double RoughPolynomials::corrected_case3(double a) const noexcept {
  const double u = a * (-1.0 / kGapSigmas);
  static_assert(kFloorPower == 16, "u8 * u8 below is the power kFloorPower");
  const double u2 = u * u, u4 = u2 * u2, u8 = u4 * u4;
  return raw_case3(a) - case3_floor * (u8 * u8);
}

RoughPolynomials rough_polynomials(double mu, RoughCoefficients source, const std::string& field) {
  if (source == RoughCoefficients::gw_solver)
    throw InputError(field + ": the gw-solver source has no polynomials; it interpolates engine/gw/default_table.csv");
  if (!(mu >= kMuMin && mu <= kMuMax)) {
    throw InputError(field + ": mu = " + to_text(mu) + " is outside [1, 50], the range of the paper's " +
                     std::string(to_string(source)) +
                     " coefficients; sdem does not extrapolate them (choose mu in [1, 50], or the gw-solver source)");
  }
  const Node n = source == RoughCoefficients::table ? from_table(mu) : from_closed_form(mu);
  RoughPolynomials p{};
  p.mu = mu;
  p.c1 = n.c1;
  p.c2 = n.c2;
  p.c3 = n.c3;
  p.d0 = n.d0;
  p.d1 = n.d1;
  p.d2 = n.d2;
  p.e0 = n.e0;
  p.e1 = n.e1;
  p.e2 = n.e2;
  p.e3 = n.e3;
  p.e4 = n.e4;
  // Continuity at delta = sigma: P11*(1) must equal P12*(1) (eq. 37); the tables miss by
  // ~-0.0044, the closed forms by up to 0.024. The difference is added as jump * alpha^3, which
  // vanishes at alpha = 0 (the Hertz limit, eq. 39) and is largest where it must close the gap.
  p.case1_jump = p.raw_case2(1.0) - p.raw_case1(1.0);
  // Continuity at delta = -3 sigma: P13*(-3) must be 0; the tables give |P13*(-3)| <= 0.005. The
  // value is removed with the weight (alpha'/-3)^16, which is 1 at -3, 0.01 at -2.25 and 1.5e-5
  // at -1.5, so the tabulated values away from -3 are untouched.
  p.case3_floor = p.raw_case3(-kGapSigmas);
  // Monotone envelope of case III: the running maximum of P13* from -3 upwards. Where the
  // quartic dips (mu = 1 between -3 and -2.4, mu = 4 around -2.4), P13* is held at its last
  // maximum until the curve climbs back to it. Found on a fine grid, refined by bisection.
  for (int i = 0; i < 2; ++i) {
    p.flat_from[i] = 1.0;  // empty
    p.flat_to[i] = 0.0;
    p.flat_value[i] = 0.0;
  }
  const int n_grid = 1500;
  auto grid = [&](int i) { return -kGapSigmas + kGapSigmas * i / n_grid; };
  double best = p.corrected_case3(-kGapSigmas), best_at = -kGapSigmas;
  int dips = 0;
  for (int i = 1; i <= n_grid && dips < 2; ++i) {
    const double v = p.corrected_case3(grid(i));
    if (v >= best) {
      best = v;
      best_at = grid(i);
      continue;
    }
    // Refine the local maximum between the grid points around best_at (ternary search).
    {
      double lo = std::max(-kGapSigmas, best_at - kGapSigmas / n_grid), hi = grid(i);
      for (int it = 0; it < 100; ++it) {
        const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
        (p.corrected_case3(m1) < p.corrected_case3(m2) ? lo : hi) =
            (p.corrected_case3(m1) < p.corrected_case3(m2) ? m1 : m2);
      }
      const double top = 0.5 * (lo + hi);
      if (p.corrected_case3(top) > best) {
        best = p.corrected_case3(top);
        best_at = top;
      }
    }
    int j = i;
    while (j <= n_grid && p.corrected_case3(grid(j)) < best) ++j;
    double lo = grid(j - 1), hi = grid(std::min(j, n_grid));
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (p.corrected_case3(mid) < best ? lo : hi) = mid;
    }
    p.flat_from[dips] = best_at;
    p.flat_to[dips] = hi;
    p.flat_value[dips] = best;
    ++dips;
    i = j;
    best = p.corrected_case3(hi);
    best_at = hi;
  }
  p.flats = dips;
  p.c3_jump = p.c3 + p.case1_jump;
  p.two_c2 = 2.0 * p.c2;
  p.two_e2 = 2.0 * p.e2;
  p.three_e3 = 3.0 * p.e3;
  p.floor_slope = p.case3_floor * kFloorPower / kGapSigmas;
  p.three_c3_jump = 3.0 * p.c3_jump;
  p.four_e4 = 4.0 * p.e4;
  p.minus_floor = -p.case3_floor;
  return p;
}

const RoughPolynomials& RoughSource::polynomials_for(double mu) const noexcept {
  double t = std::log(mu) / std::log(kMuMax) * (kMuGrid - 1);
  t = t > 0.0 ? t : 0.0;  // mu <= 1 (and the mu = 0 of a smooth lane, whose result is unused)
  int i = static_cast<int>(std::nearbyint(t));
  i = i > kMuGrid - 1 ? kMuGrid - 1 : i;
  return (*grid)[static_cast<std::size_t>(i)];
}

double mu_min(RoughCoefficients source) {
  return source == RoughCoefficients::gw_solver ? gw::default_table().mu_min() : kMuMin;
}
double mu_max(RoughCoefficients source) {
  return source == RoughCoefficients::gw_solver ? gw::default_table().mu_max() : kMuMax;
}

void validate(const RoughGwParams& p, const std::string& where) {
  check_parameters(p, where);
  if ((p.asperity_density > 0.0) != (p.asperity_radius > 0.0))
    throw InputError(where + "/asperity_radius: asperity_density and asperity_radius must be given together (eq. 18)");
  if (p.per_contact_mu()) return;  // mu comes from eq. 18 per contact, checked per pair
  const double lo = mu_min(p.coefficients), hi = mu_max(p.coefficients);
  if (!(p.mu >= lo && p.mu <= hi))
    throw InputError(where + "/mu: must be in [" + to_text(lo) + ", " + to_text(hi) + "] for the " +
                     std::string(to_string(p.coefficients)) + " coefficients (got " + to_text(p.mu) + ")" +
                     (p.coefficients == RoughCoefficients::gw_solver
                          ? std::string("; sdem gw-table tabulates other ranges")
                          : std::string("; \"coefficients\": \"gw-solver\" covers [0.5, 100]")));
}

RoughSource make_rough_source(const RoughGwParams& p, const std::string& where) {
  validate(p, where);
  RoughSource s;
  if (p.coefficients == RoughCoefficients::gw_solver) {
    const gw::Table& t = gw::default_table();
    s.gw_table = &t;
    s.kind = RoughSource::Kind::gw_blend;
    if (!p.per_contact_mu()) {  // one mu: its curve, read four contacts at a time
      s.kind = RoughSource::Kind::gw_curve;
      s.gw_curve = std::make_shared<const gw::Table::Curve>(t.curve(p.mu));
      s.gw_view = t.view(*s.gw_curve);
    }
    return s;  // eq. 18: the table blends the curves of the mu of each contact
  }
  if (!p.per_contact_mu()) {
    s.fixed = rough_polynomials(p.mu, p.coefficients, where + "/mu");
    s.kind = RoughSource::Kind::polynomials;
    return s;
  }
  auto grid = std::make_shared<std::vector<RoughPolynomials>>();
  grid->reserve(RoughSource::kMuGrid);
  for (int i = 0; i < RoughSource::kMuGrid; ++i) {
    const double mu =
        i == RoughSource::kMuGrid - 1 ? kMuMax : std::exp(std::log(kMuMax) * i / (RoughSource::kMuGrid - 1));
    grid->push_back(rough_polynomials(mu, p.coefficients));
  }
  s.grid = std::move(grid);
  s.kind = RoughSource::Kind::polynomial_grid;
  return s;
}

}  // namespace sdem
