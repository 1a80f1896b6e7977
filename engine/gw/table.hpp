#pragma once
/// A dense table of the modified Greenwood-Williamson model's P*(alpha', mu), computed by the
/// solver (`sdem gw-table`), and its interpolation: the `gw-solver` coefficient source of the
/// rough-gw law. docs/PHYSICS.md, "The gw-solver coefficient source".
///
/// Nodes, the same for every mu: alpha' uniform on [-3, 1] (cases II and III, P* by P_H(sigma)),
/// then alpha = sigma / delta = j / M for j = M - 1 ... 1 (case I, P* by P_H(delta)), as the paper
/// sampled its fits (section 6). The interpolant of f = P / P_H(sigma):
/// - in alpha' on [-3, 1]: monotone cubic Hermite (PCHIP, Fritsch-Butland slopes) of f;
/// - in case I: PCHIP of ln f against ln alpha' (nearly linear: f ~ alpha'^(3/2) as alpha' grows),
///   and beyond the last node P*_delta -> 1 linearly in alpha, the Hertz limit of eq. 39;
/// - in mu, first: the node values at mu are ln f linear in ln mu between mu nodes (a weighted
///   geometric mean: monotone node data stay monotone, and a force proportional to a power of mu
///   is interpolated exactly); the alpha' interpolation below then runs on those node values;
/// - at alpha' = -3: f(-3) (alpha'/-3)^16 removed on [-3, 0], as for the other sources, so the force
///   starts from zero; the weight decreases, so the curve stays monotone.
/// Each step preserves monotonicity of the node data, which the reader checks: the force is
/// continuous and non-decreasing in the overlap by construction.
#include "engine/gw/solver.hpp"

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace sdem::gw {

struct TableGrid {
  double mu_min = 0.5;     ///< [-]
  double mu_max = 100.0;   ///< [-]
  int mu_points = 33;      ///< log-spaced mu nodes [-]
  std::vector<double> mu_list;  ///< explicit mu nodes instead (ascending), e.g. the paper's seven [-]
  int points = 401;        ///< alpha' nodes on [-3, 1] [-]
  int case1_points = 100;  ///< M: case I nodes alpha = j / M, j = 1 ... M - 1 [-]
};

class Table {
 public:
  /// Reads the text format written by text(); InputError naming `source`, the line and the fix.
  static Table parse(std::string_view text, const std::string& source);

  /// Computes a table with the modified model, one mu node per task on `threads` threads (the
  /// result does not depend on the thread count). `command` is recorded in the header.
  /// `progress(done, total)` is called after each mu node (from any thread, serialised).
  static Table compute(const TableGrid& grid, const SolverOptions& solver, const std::string& command,
                       int threads, const std::function<void(int, int)>& progress = {});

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
  /// contact). Layout: f at the nodes on [-3, 1], then ln f at the case I nodes from alpha' = 1.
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

  /// Node data, for tests: alpha' of node k (all cases), and P / P_H(sigma) there at mu node i.
  int nodes() const noexcept { return static_cast<int>(alpha_prime_.size()); }
  double node_alpha_prime(int k) const noexcept { return alpha_prime_[k]; }
  double node_force(int mu_node, int k) const noexcept { return curves_[mu_node].f[k]; }

 private:
  void finish();  ///< node abscissae and logarithms of the node values
  template <class Y, class S>
  double interpolate(double alpha_prime, const Y& y, const S& slope_of, double& slope) const noexcept;
  template <class Y>
  double node_slope(const Y& y, int j) const noexcept;
  Value with_floor(double alpha_prime, double f, double slope, double f3) const noexcept;
  double blended(const Blend& b, int j) const noexcept;

  struct Node {
    std::vector<double> f;   ///< P / P_H(sigma) at every node
    std::vector<double> lf;  ///< ln f
  };
  std::string command_;
  int points_ = 0;        ///< nodes on [-3, 1]
  int case1_points_ = 0;  ///< M
  std::vector<double> mu_;
  std::vector<double> alpha_prime_;  ///< node abscissae: [-3, 1], then M / j for j = M-1 ... 1
  std::vector<double> log_alpha_prime_;  ///< ln alpha' of the case I part (index from points_ - 1)
  std::vector<Node> curves_;
};

/// The table shipped with sdem (engine/gw/default_table.csv, generated by the command in its
/// header), parsed once.
const Table& default_table();

}  // namespace sdem::gw
