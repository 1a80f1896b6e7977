// The Greenwood-Williamson solver's speed and convergence, one core.
//  1. One P* (modified model, 128 annuli, cold start) at several alpha' and mu: median of 21,
//     with the same-run baseline of one dense 128 x 128 LU factorisation (Eigen), so the figure
//     reads as "k LUs" on any machine.
//  2. A table the size of the paper's: 7 mu (1, 2, 4, 10, 20, 35, 50) x (1001 alpha' on [-3, 1]
//     + 199 case I points), with continuation, on one thread: 3 rounds.
//  3. The grid-convergence study of docs/PHYSICS.md: P* on 32 ... 1024 annuli and the ratio of
//     successive differences (4 for second order).
// Usage: bench_gw [--no-table] [--no-convergence]
#include "engine/gw/solver.hpp"
#include "engine/gw/table.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <vector>

namespace {
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
}  // namespace

int main(int argc, char** argv) {
  bool table = true, convergence = true;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--no-table")) table = false;
    if (!std::strcmp(argv[i], "--no-convergence")) convergence = false;
  }
  using namespace sdem::gw;
  solve(Model::modified, 10.0, 0.5);  // summit table and influence matrix, built once

  // Baseline: one LU of a 128 x 128 matrix like the Jacobian (I + A D).
  const Eigen::MatrixXd j = Eigen::MatrixXd::Identity(128, 128) + 0.03 * unit_influence(128);
  std::vector<double> lu_t;
  for (int k = 0; k < 201; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(j);
    lu_t.push_back(seconds_since(t0));
    if (lu.matrixLU()(0, 0) == 0.0) std::printf("?");
  }
  const double lu_ms = 1e3 * median(lu_t);
  std::printf("baseline: one 128 x 128 dense LU %.3f ms (median of 201)\n", lu_ms);
  std::printf("one P*, modified model, 128 annuli, cold start (median of 21):\n");
  std::printf("%6s %8s %10s %6s %10s\n", "mu", "alpha'", "ms", "iter", "LUs");
  double worst = 0.0;
  for (double mu : {1.0, 10.0, 50.0})
    for (double ap : {-2.25, -0.75, 0.0, 0.5, 1.0, 3.0, 100.0}) {
      std::vector<double> t;
      int it = 0;
      for (int k = 0; k < 21; ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        it = solve(Model::modified, mu, ap).iterations;
        t.push_back(seconds_since(t0));
      }
      const double ms = 1e3 * median(t);
      worst = std::max(worst, ms);
      std::printf("%6g %8g %10.3f %6d %10.1f\n", mu, ap, ms, it, ms / lu_ms);
    }
  std::printf("slowest median %.3f ms\n", worst);

  if (table) {
    TableGrid g;
    g.mu_list = {1, 2, 4, 10, 20, 35, 50};
    g.points = 1001;
    g.case1_points = 200;
    std::vector<double> t;
    for (int round = 0; round < 3; ++round) {
      const auto t0 = std::chrono::steady_clock::now();
      const Table tb = Table::compute(g, SolverOptions{}, "bench", 1);
      t.push_back(seconds_since(t0));
      std::printf("paper-size table (7 mu x %d points), 1 thread: %.2f s\n", tb.nodes(), t.back());
    }
    std::printf("paper-size table median %.2f s, %.3f ms per point\n", median(t), 1e3 * median(t) / (7 * 1200));
  }

  if (convergence) {
    std::printf("grid convergence (modified model): P* on N annuli; ratio of successive differences\n");
    for (double mu : {1.0, 10.0, 50.0})
      for (double ap : {-1.5, 0.0, 0.5, 3.0, 100.0}) {
        std::printf("mu %4g alpha' %6g:", mu, ap);
        double prev = 0.0, prev_d = 0.0;
        for (int n : {32, 64, 128, 256, 512, 1024}) {
          SolverOptions o;
          o.cells = n;
          const double p = solve(Model::modified, mu, ap, o).p_star;
          if (n > 32) {
            const double d = prev - p;
            if (n > 64) std::printf(" %5.2f", prev_d / d);
            prev_d = d;
          }
          prev = p;
        }
        SolverOptions o;
        const double p128 = solve(Model::modified, mu, ap, o).p_star;
        std::printf("  | P*(1024) %.8f, error at 128: %.1e\n", prev, std::abs(p128 - prev) / prev);
      }
  }
  return 0;
}
