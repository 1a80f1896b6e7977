#pragma once
/// A dense table of the modified Greenwood-Williamson model's P*(alpha', mu), computed by the
/// solver (`sdem gw-table`), and its interpolation: the `gw-solver` coefficient source of the
/// rough-gw law. docs/PHYSICS.md, "Greenwood-Williamson solver".
///
/// Nodes, the same for every mu: alpha' uniform on [-3, 1] (cases II and III, P* by P_H(sigma)),
/// then alpha = sigma / delta = j / M for j = M - 1 ... 1 (case I, P* by P_H(delta)), as the paper
/// sampled its fits (section 6). The interpolant of f = P / P_H(sigma) = alpha'^1.5 + g, with
/// alpha'^1.5 the Hertz part (alpha' > 0, eq. 28) and g the summits' share:
/// - in mu, first: the node values of g at mu are ln g linear in ln mu between mu nodes (a weighted
///   geometric mean: monotone node data stay monotone, and a force proportional to a power of mu
///   is interpolated exactly);
/// - in alpha': monotone cubic Hermite (PCHIP, Fritsch-Butland slopes) of g over all nodes, and
///   beyond the last node g ~ sqrt(alpha'), i.e. P*_delta -> 1 linearly in alpha (eq. 39);
/// - at alpha' = -3: f(-3) (alpha'/-3)^16 removed on [-3, 0], as for the other sources, so the force
///   starts from zero; the weight decreases, so the curve stays monotone.
/// No logarithm or exponential per contact: the force loop evaluates it four contacts at a time.
/// Each step preserves monotonicity of the node data of g, which the reader checks, and adds the
/// non-decreasing Hertz part: the force is continuous and non-decreasing by construction.
#include "engine/core/simd.hpp"
#include "engine/gw/solver.hpp"

#include <functional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace sdem::gw {

namespace detail {
constexpr double kReachStart = -3.0;  ///< eq. 43: the law acts for alpha' > -3
constexpr int kFloorPower = 16;       ///< f(-3) (alpha'/-3)^16 removed on [-3, 0], as the other sources do

/// Cubic Hermite on one interval of width w: value, and derivative in x (t in [0, 1]). For double
/// and simd::Real alike, the same operations in the same order (the same bits per lane).
template <class T>
SDEM_ALWAYS_INLINE T hermite(T y0, T y1, T m0, T m1, T w, T t, T& derivative) noexcept {
  const T t2 = t * t, t3 = t2 * t;
  const T value =
      (2 * t3 - 3 * t2 + 1) * y0 + (t3 - 2 * t2 + t) * w * m0 + (-2 * t3 + 3 * t2) * y1 + (t3 - t2) * w * m1;
  derivative =
      ((6 * t2 - 6 * t) * y0 + (3 * t2 - 4 * t + 1) * w * m0 + (-6 * t2 + 6 * t) * y1 + (3 * t2 - 2 * t) * w * m1) / w;
  return value;
}

/// The arrays of one curve: node abscissae x (uniform on [-3, 1], then M / j), the summit force
/// g = P / P_H(sigma) - alpha'^1.5 (alpha' > 0) at the nodes, its PCHIP slopes.
struct CurveView {
  const double* x;
  const double* y;
  const double* m;
  int points;      ///< nodes on [-3, 1]
  int case1;       ///< M
  double width;    ///< 4 / (points - 1)
  double g_last;   ///< y at the last node
  double g_first;  ///< y at alpha' = -3
};

inline long to_index(double q) noexcept { return static_cast<long>(q); }  // truncation
inline simd::Mask to_index(simd::Real q) noexcept { return __builtin_convertvector(q, simd::Mask); }
inline double at(const double* a, long i) noexcept { return a[i]; }
inline simd::Real at(const double* a, simd::Mask i) noexcept { return simd::gather(a, i); }
inline long clamp_index(long i, long lo, long hi) noexcept { return i < lo ? lo : (i > hi ? hi : i); }
inline simd::Mask clamp_index(simd::Mask i, long lo, long hi) noexcept {
  i = i < lo ? simd::Mask{} + lo : i;
  return i > hi ? simd::Mask{} + hi : i;
}

/// The continuity correction at -3 sigma (for alpha' < 0) and the clamp at 0.
template <class T>
SDEM_ALWAYS_INLINE void floor_and_clamp(T ap, double f3, T& f, T& slope) noexcept {
  const T u = ap / kReachStart;
  const T u2 = u * u, u4 = u2 * u2, u8 = u4 * u4, u15 = u8 * u4 * u2 * u;
  const T fc = f - f3 * u15 * u;
  const T sc = slope + f3 * kFloorPower / -kReachStart * u15;
  const auto gap = ap < 0.0;
  f = vmax(select(gap, fc, f), constant<T>(0.0));
  slope = vmax(select(gap, sc, slope), constant<T>(0.0));
}

/// The interval of alpha': uniform on [-3, 1], then case I nodes alpha' = M / (M - i), from
/// i = M (1 - 1/alpha'). Truncation and clamping (alpha' <= -3 lanes are masked by the caller).
template <class T>
SDEM_ALWAYS_INLINE auto locate(const CurveView& v, T ap) noexcept {
  const auto uniform = clamp_index(to_index((ap - kReachStart) / v.width), 0, v.points - 2);
  const T a1 = vmax(ap, constant<T>(1.0));
  const auto case1 = clamp_index(to_index(v.case1 * (1.0 - 1.0 / a1)), 0, v.case1 - 2) + (v.points - 1);
  return ap <= 1.0 ? uniform : case1;
}

/// f = alpha'^1.5 (alpha' > 0, the Hertz part) + g(alpha') and its slope, from the interval k and
/// its node values; beyond the last node g = g_last sqrt(alpha' / alpha'_last) (P*_delta -> 1
/// linearly in alpha, eq. 39); then the continuity correction at -3 sigma and the clamp.
template <class T, class I>
SDEM_ALWAYS_INLINE void interpolate_at(const CurveView& v, T ap, I k, T y0, T y1, T m0, T m1, double g_last,
                                       double g_first, T& f, T& slope) noexcept {
  const T x0 = at(v.x, k), x1 = at(v.x, k + 1);
  const T w = x1 - x0;
  T dg;
  T g = hermite<T>(y0, y1, m0, m1, w, (ap - x0) / w, dg);
  const double last = v.x[v.points + v.case1 - 2];
  const auto beyond = ap >= last;
  const T root = vsqrt(vmax(ap, constant<T>(0.0)));
  const T far = g_last * vsqrt(ap / last);
  g = select(beyond, far, g);
  dg = select(beyond, 0.5 * far / ap, dg);
  const auto touching = ap > 0.0;
  f = select(touching, ap * root + g, g);
  slope = select(touching, 1.5 * root + dg, dg);
  floor_and_clamp(ap, g_first, f, slope);
}

template <class T>
SDEM_ALWAYS_INLINE void interpolate(const CurveView& v, T ap, T& f, T& slope) noexcept {
  const auto k = locate(v, ap);
  interpolate_at(v, ap, k, at(v.y, k), at(v.y, k + 1), at(v.m, k), at(v.m, k + 1), v.g_last, v.g_first, f, slope);
}
}  // namespace detail

struct TableGrid {
  double mu_min = 0.5;          ///< [-]
  double mu_max = 100.0;        ///< [-]
  int mu_points = 33;           ///< log-spaced mu nodes [-]
  std::vector<double> mu_list;  ///< explicit mu nodes instead (ascending), e.g. the paper's seven [-]
  int points = 401;             ///< alpha' nodes on [-3, 1] [-]
  int case1_points = 100;       ///< M: case I nodes alpha = j / M, j = 1 ... M - 1 [-]
};

class Table {
 public:
  /// Reads the text format written by text(); InputError naming `source`, the line and the fix.
  static Table parse(std::string_view text, const std::string& source);

  /// Computes a table with the modified model, one mu node per task on `threads` threads (the
  /// result does not depend on the thread count). `command` is recorded in the header.
  /// `progress(done, total)` is called after each mu node (from any thread, serialised).
  static Table compute(const TableGrid& grid, const SolverOptions& solver, const std::string& command, int threads,
                       const std::function<void(int, int)>& progress = {});

  /// The text format: comment lines (#), a header, then mu,alpha_prime,normalisation,p_star rows.
  std::string text() const;

  double mu_min() const noexcept { return mu_.front(); }
  double mu_max() const noexcept { return mu_.back(); }
  const std::vector<double>& mu_nodes() const noexcept { return mu_; }
  const std::string& command() const noexcept { return command_; }

  struct Blend {
    int node = 0;         ///< lower mu node
    double weight = 0.0;  ///< weight of node + 1, in [0, 1]
  };
  /// The mu interpolation weights (mu clamped to the table's range; callers check it).
  Blend blend(double mu) const noexcept;

  /// The interpolant's nodes and slopes at one mu, precomputed (a law with one mu for every
  /// contact): the summits' share g at every node and its PCHIP slopes.
  struct Curve {
    std::vector<double> y;
    std::vector<double> slope;
  };
  Curve curve(double mu) const;

  struct Value {
    double force = 0.0;  ///< f = P / P_H(sigma) [-]
    double slope = 0.0;  ///< df / d alpha' [-]
  };
  /// The interpolant at alpha' (0 below -3, where eq. 43 ends). The three forms give the same
  /// bits for the same mu: the curve form reads what the blend form computes.
  Value evaluate(double alpha_prime, const Curve& c) const noexcept;
  Value evaluate(double alpha_prime, const Blend& b) const noexcept;
  Value evaluate(double alpha_prime, double mu) const noexcept { return evaluate(alpha_prime, blend(mu)); }
  /// The arrays of a curve, for detail::interpolate (the force loop's vector path).
  detail::CurveView view(const Curve& c) const noexcept;

  /// For the force loop's vector path: the nodes on [-3, 1] (uniform, width 4 / (points - 1)).
  int uniform_points() const noexcept { return points_; }
  double uniform_width() const noexcept { return 4.0 / (points_ - 1); }
  const double* node_abscissae() const noexcept { return alpha_prime_.data(); }

  /// Node data, for tests: alpha' of node k (all cases), and P / P_H(sigma) there at mu node i.
  int nodes() const noexcept { return static_cast<int>(alpha_prime_.size()); }
  double node_alpha_prime(int k) const noexcept { return alpha_prime_[k]; }
  double node_force(int mu_node, int k) const noexcept { return curves_[mu_node].f[k]; }

 private:
  void finish();  ///< node abscissae, the summits' share g of the node values and ln g
  template <class Y>
  double node_slope(const Y& y, int j) const noexcept;
  double blended(const Blend& b, int j) const noexcept;

  struct Node {
    std::vector<double> f;   ///< P / P_H(sigma) at every node
    std::vector<double> g;   ///< f - alpha'^1.5 for alpha' > 0 (the summits' share), f otherwise
    std::vector<double> lg;  ///< ln g
  };
  std::string command_;
  int points_ = 0;        ///< nodes on [-3, 1]
  int case1_points_ = 0;  ///< M
  std::vector<double> mu_;
  std::vector<double> alpha_prime_;  ///< node abscissae: [-3, 1], then M / j for j = M-1 ... 1
  std::vector<Node> curves_;
};

/// The table shipped with sdem (engine/gw/default_table.csv, generated by the command in its
/// header), parsed once.
const Table& default_table();

}  // namespace sdem::gw
