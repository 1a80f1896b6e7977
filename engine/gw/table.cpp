#include "engine/gw/table.hpp"

#include "engine/core/error.hpp"
#include "engine/core/simd.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <sstream>

namespace sdem::gw {

extern const char* const kDefaultTableText;  // generated from engine/gw/default_table.csv

namespace {

using detail::kReachStart;

/// The PCHIP slope at node k of n (Fritsch-Butland weighted harmonic mean inside, the
/// shape-preserving three-point formula at the ends), from the nodes next to it only: the cubic
/// Hermite interpolant of monotone data with these slopes is monotone.
template <class X, class Y>
double pchip_slope(const X& x, const Y& y, int n, int k) noexcept {
  if (n == 2) return (y(1) - y(0)) / (x(1) - x(0));
  auto end_slope = [](double h0, double h1, double d0, double d1) {
    double s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if (s * d0 <= 0.0)
      s = 0.0;
    else if (d0 * d1 <= 0.0 && std::abs(s) > 3.0 * std::abs(d0))
      s = 3.0 * d0;
    return s;
  };
  if (k == 0) {
    const double h0 = x(1) - x(0), h1 = x(2) - x(1);
    return end_slope(h0, h1, (y(1) - y(0)) / h0, (y(2) - y(1)) / h1);
  }
  if (k == n - 1) {
    const double h0 = x(n - 1) - x(n - 2), h1 = x(n - 2) - x(n - 3);
    return end_slope(h0, h1, (y(n - 1) - y(n - 2)) / h0, (y(n - 2) - y(n - 3)) / h1);
  }
  const double h0 = x(k) - x(k - 1), h1 = x(k + 1) - x(k);
  const double d0 = (y(k) - y(k - 1)) / h0, d1 = (y(k + 1) - y(k)) / h1;
  if (d0 * d1 <= 0.0) return 0.0;
  const double w1 = 2.0 * h1 + h0, w2 = h1 + 2.0 * h0;
  return (w1 + w2) / (w1 / d0 + w2 / d1);
}

std::string line_error(const std::string& source, int line, const std::string& what) {
  return source + ":" + std::to_string(line) + ": " + what;
}

}  // namespace

void Table::finish() {
  // Node abscissae from the grid sizes (the same for every mu).
  alpha_prime_.clear();
  for (int k = 0; k < points_; ++k) alpha_prime_.push_back(k == points_ - 1 ? 1.0 : -3.0 + 4.0 * k / (points_ - 1));
  for (int i = 1; i < case1_points_; ++i)
    alpha_prime_.push_back(static_cast<double>(case1_points_) / (case1_points_ - i));
  for (Node& c : curves_) {
    c.g.clear();
    c.lg.clear();
    for (std::size_t k = 0; k < c.f.size(); ++k) {
      const double ap = alpha_prime_[k];
      c.g.push_back(ap > 0.0 ? c.f[k] - ap * std::sqrt(ap) : c.f[k]);  // the summits' share
      c.lg.push_back(std::log(c.g.back()));
    }
  }
}

// The summit force at node j and a mu between nodes: geometric in mu (ln g linear in ln mu).
double Table::blended(const Blend& b, int j) const noexcept {
  const Node& lo = curves_[b.node];
  if (b.weight == 0.0) return lo.g[j];
  const Node& hi = curves_[b.node + 1];
  return std::exp((1.0 - b.weight) * lo.lg[j] + b.weight * hi.lg[j]);
}

template <class Y>
double Table::node_slope(const Y& y, int j) const noexcept {
  return pchip_slope([this](int i) { return alpha_prime_[i]; }, y, nodes(), j);
}

Table::Curve Table::curve(double mu) const {
  const Blend b = blend(mu);
  Curve c;
  for (int j = 0; j < nodes(); ++j) c.y.push_back(blended(b, j));
  auto y = [&c](int j) { return c.y[j]; };
  for (int j = 0; j < nodes(); ++j) c.slope.push_back(node_slope(y, j));
  return c;
}

Table::Blend Table::blend(double mu) const noexcept {
  if (mu_.size() < 2 || mu <= mu_.front()) return {0, 0.0};
  if (mu >= mu_.back()) return {static_cast<int>(mu_.size()) - 2, 1.0};
  const auto it = std::upper_bound(mu_.begin(), mu_.end(), mu);
  const int i = static_cast<int>(it - mu_.begin()) - 1;
  const double t = (std::log(mu) - std::log(mu_[i])) / (std::log(mu_[i + 1]) - std::log(mu_[i]));
  return {i, t};
}

Table::Value Table::evaluate(double ap, const Curve& c) const noexcept {
  if (!(ap > kReachStart)) return {0.0, 0.0};
  const detail::CurveView v = view(c);
  double f = 0.0, slope = 0.0;
  detail::interpolate(v, ap, f, slope);
  return {f, slope};
}

Table::Value Table::evaluate(double ap, const Blend& b) const noexcept {
  if (!(ap > kReachStart)) return {0.0, 0.0};
  // The curve's arithmetic, with the four node values and slopes it reads computed here.
  auto y = [this, &b](int j) { return blended(b, j); };
  const detail::CurveView v = view(Curve{});
  const long k = detail::locate(v, ap);
  const double g_last = y(nodes() - 1);
  double f = 0.0, slope = 0.0;
  detail::interpolate_at(v, ap, k, y(static_cast<int>(k)), y(static_cast<int>(k) + 1),
                         node_slope(y, static_cast<int>(k)), node_slope(y, static_cast<int>(k) + 1), g_last, y(0), f,
                         slope);
  return {f, slope};
}

detail::CurveView Table::view(const Curve& c) const noexcept {
  return {alpha_prime_.data(),
          c.y.data(),
          c.slope.data(),
          points_,
          case1_points_,
          uniform_width(),
          c.y.empty() ? 0.0 : c.y.back(),
          c.y.empty() ? 0.0 : c.y.front()};
}

std::string Table::text() const {
  std::string out;
  out += "# sdem Greenwood-Williamson table: P* of the modified model, normalised as eq. 43 (docs/PHYSICS.md)\n";
  out += "# command: " + command_ + "\n";
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "# nodes: %zu mu in [%.10g, %.10g]; alpha' %d uniform on [-3, 1]; case I alpha = j / %d\n", mu_.size(),
                mu_.front(), mu_.back(), points_, case1_points_);
  out += buf;
  out += "mu,alpha_prime,normalisation,p_star\n";
  for (std::size_t i = 0; i < mu_.size(); ++i) {
    for (std::size_t k = 0; k < alpha_prime_.size(); ++k) {
      const double ap = alpha_prime_[k];
      const bool delta = ap > 1.0;
      const double p = delta ? curves_[i].f[k] / std::pow(ap, 1.5) : curves_[i].f[k];
      std::snprintf(buf, sizeof buf, "%.10g,%.10g,%s,%.9g\n", mu_[i], ap, delta ? "delta" : "sigma", p);
      out += buf;
    }
  }
  return out;
}

Table Table::parse(std::string_view text, const std::string& source) {
  Table t;
  std::istringstream in{std::string(text)};
  std::string line;
  int number = 0;
  bool header = false;
  struct Row {
    double mu, ap, p;
    bool delta;
    int line;
  };
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (line.rfind("# command: ", 0) == 0) t.command_ = line.substr(11);
      continue;
    }
    if (!header) {
      if (line != "mu,alpha_prime,normalisation,p_star")
        throw InputError(line_error(source, number,
                                    "expected the header mu,alpha_prime,normalisation,p_star (got '" + line +
                                        "'); write tables with sdem gw-table"));
      header = true;
      continue;
    }
    Row r{};
    r.line = number;
    std::string f[4];
    std::stringstream ls(line);
    int n = 0;
    while (n < 5 && std::getline(ls, f[std::min(n, 3)], ',')) ++n;
    if (n != 4)
      throw InputError(line_error(
          source, number, "expected 4 fields mu,alpha_prime,normalisation,p_star (got " + std::to_string(n) + ")"));
    auto number_of = [&](const std::string& s, const char* name) {
      double v = 0.0;
      const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
      if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v))
        throw InputError(line_error(source, number, std::string(name) + ": not a number ('" + s + "')"));
      return v;
    };
    r.mu = number_of(f[0], "mu");
    r.ap = number_of(f[1], "alpha_prime");
    if (f[2] != "sigma" && f[2] != "delta")
      throw InputError(line_error(source, number, "normalisation: must be sigma or delta (got '" + f[2] + "')"));
    r.delta = f[2] == "delta";
    r.p = number_of(f[3], "p_star");
    if (r.delta != (r.ap > 1.0))
      throw InputError(line_error(source, number,
                                  "normalisation: eq. 43 uses " + std::string(r.ap > 1.0 ? "delta" : "sigma") +
                                      " at alpha' = " + to_text(r.ap)));
    if (!(r.mu > 0.0)) throw InputError(line_error(source, number, "mu: must be > 0 (got " + to_text(r.mu) + ")"));
    if (!(r.p >= 0.0)) throw InputError(line_error(source, number, "p_star: must be >= 0 (got " + to_text(r.p) + ")"));
    rows.push_back(r);
  }
  if (rows.empty()) throw InputError(source + ": no table rows; write tables with sdem gw-table");
  // Grid sizes from the first mu's rows.
  std::size_t per_mu = 0;
  int sigma_rows = 0, delta_rows = 0;
  while (per_mu < rows.size() && rows[per_mu].mu == rows[0].mu) {
    (rows[per_mu].delta ? delta_rows : sigma_rows)++;
    ++per_mu;
  }
  if (sigma_rows < 3)
    throw InputError(source + ": needs at least 3 alpha' nodes on [-3, 1] per mu (got " + std::to_string(sigma_rows) +
                     ")");
  if (rows.size() % per_mu != 0)
    throw InputError(source + ": every mu needs the same " + std::to_string(per_mu) + " rows (" +
                     std::to_string(rows.size()) + " rows in all)");
  t.points_ = sigma_rows;
  t.case1_points_ = delta_rows + 1;
  t.finish();  // abscissae only (no curves yet)
  for (std::size_t start = 0; start < rows.size(); start += per_mu) {
    const double mu = rows[start].mu;
    if (!t.mu_.empty() && !(mu > t.mu_.back()))
      throw InputError(line_error(source, rows[start].line,
                                  "mu: must increase from one block to the next (got " + to_text(mu) + " after " +
                                      to_text(t.mu_.back()) + ")"));
    Node c;
    for (std::size_t k = 0; k < per_mu; ++k) {
      const Row& r = rows[start + k];
      const double expected = t.alpha_prime_[k];
      if (r.mu != mu)
        throw InputError(line_error(source, r.line,
                                    "mu: the block of mu " + to_text(mu) + " has " + std::to_string(per_mu) +
                                        " rows; this row has mu " + to_text(r.mu)));
      if (std::abs(r.ap - expected) > 1e-8 * std::max(1.0, std::abs(expected)))
        throw InputError(line_error(
            source, r.line, "alpha_prime: the grid has " + to_text(expected) + " here (got " + to_text(r.ap) + ")"));
      const double f = r.delta ? r.p * std::pow(expected, 1.5) : r.p;
      if (!c.f.empty() && f < c.f.back())
        throw InputError(line_error(source, r.line,
                                    "p_star: the force must not fall as alpha' grows (" + to_text(f) + " after " +
                                        to_text(c.f.back()) + " in units of P_H(sigma))"));
      const double g = expected > 0.0 ? f - expected * std::sqrt(expected) : f;
      if (!(g > 0.0))
        throw InputError(line_error(source, r.line,
                                    "p_star: the summits' share P / P_H(sigma) - alpha'^1.5 must be > 0 "
                                    "(got " +
                                        to_text(g) + "; the Gaussian summits always touch)"));
      if (!c.f.empty()) {
        const double ap0 = t.alpha_prime_[k - 1];
        const double g0 = ap0 > 0.0 ? c.f.back() - ap0 * std::sqrt(ap0) : c.f.back();
        if (g < g0)
          throw InputError(line_error(source, r.line,
                                      "p_star: the summits' share of the force must not fall as "
                                      "alpha' grows (" +
                                          to_text(g) + " after " + to_text(g0) + ")"));
      }
      c.f.push_back(f);
    }
    t.mu_.push_back(mu);
    t.curves_.push_back(std::move(c));
  }
  t.finish();
  return t;
}

Table Table::compute(const TableGrid& g, const SolverOptions& solver, const std::string& command, int threads,
                     const std::function<void(int, int)>& progress) {
  if (!g.mu_list.empty()) {
    for (std::size_t i = 0; i < g.mu_list.size(); ++i)
      if (!(g.mu_list[i] > 0.0 && g.mu_list[i] <= kMaxMu) || (i > 0 && !(g.mu_list[i] > g.mu_list[i - 1])))
        throw InputError("--mu: the nodes must be in (0, 1e12] and increasing (got " + to_text(g.mu_list[i]) +
                         " at position " + std::to_string(i + 1) + ")");
    if (g.mu_list.size() < 2) throw InputError("--mu: give at least two nodes");
  } else if (!(g.mu_min > 0.0) || !(g.mu_max > g.mu_min) || !(g.mu_max <= kMaxMu))
    throw InputError("--mu-min, --mu-max: need 0 < mu-min < mu-max <= 1e12 (got " + to_text(g.mu_min) + ", " +
                     to_text(g.mu_max) + ")");
  if (g.mu_list.empty() && (g.mu_points < 2 || g.mu_points > 10000))
    throw InputError("--mu-points: must be in [2, 10000] (got " + std::to_string(g.mu_points) + ")");
  if (g.points < 3 || g.points > 100000)
    throw InputError("--points: must be in [3, 100000] (got " + std::to_string(g.points) + ")");
  if (g.case1_points < 2 || g.case1_points > 100000)
    throw InputError("--case1-points: must be in [2, 100000] (got " + std::to_string(g.case1_points) + ")");
  if (threads < 1) throw InputError("--threads: must be >= 1 (got " + std::to_string(threads) + ")");
  Table t;
  t.command_ = command;
  t.points_ = g.points;
  t.case1_points_ = g.case1_points;
  t.finish();
  const int n = g.mu_list.empty() ? g.mu_points : static_cast<int>(g.mu_list.size());
  for (int i = 0; i < n; ++i) {
    const double l = std::log(g.mu_min) + (std::log(g.mu_max) - std::log(g.mu_min)) * i / (n - 1);
    if (!g.mu_list.empty())
      t.mu_.push_back(g.mu_list[i]);
    else
      t.mu_.push_back(i == 0 ? g.mu_min : (i == n - 1 ? g.mu_max : std::exp(l)));
  }
  t.curves_.resize(n);
  std::mutex mutex;
  int done = 0;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& range) {
      for (int i = range.begin(); i != range.end(); ++i) {
        // Continuation in alpha': each solve starts from its neighbour's displacement.
        Node c;
        Solution previous;
        bool have = false;
        for (double ap : t.alpha_prime_) {
          Solution s = solve(Model::modified, t.mu_[i], ap, solver, have ? &previous : nullptr);
          c.f.push_back(s.force_sigma);
          previous = std::move(s);
          have = true;
        }
        // The model's force rises with alpha'; a fall beyond rounding would be a solver defect.
        for (std::size_t k = 1; k < c.f.size(); ++k) {
          if (c.f[k] < c.f[k - 1] * (1.0 - 1e-12))
            throw RunFailure("gw-table: P* falls between alpha' " + to_text(t.alpha_prime_[k - 1]) + " and " +
                             to_text(t.alpha_prime_[k]) + " at mu " + to_text(t.mu_[i]) +
                             "; refine the grid (--cells) or the nodes");
          c.f[k] = std::max(c.f[k], c.f[k - 1]);
        }
        t.curves_[i] = std::move(c);
        if (progress) {
          std::lock_guard<std::mutex> lock(mutex);
          progress(++done, n);
        }
      }
    });
  });
  t.finish();
  return t;
}

const Table& default_table() {
  static const Table t = Table::parse(kDefaultTableText, "engine/gw/default_table.csv");
  return t;
}

}  // namespace sdem::gw
