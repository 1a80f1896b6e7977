// Two simulations that share nothing, in one process, on sdem's team of two threads: each step
// posts one job whose part t steps simulation t (one thread each), then JOBS - 1 empty jobs, as
// a two-thread step posts three (kick, pairs, gather). What two threads give when no cache line
// is shared between them, with the team's hand-overs and the process's one address space: the
// ceiling of a two-thread step (docs/notes/performance-journal.md, "Issue 15, twelfth part").
// Usage: bench_independent PACKING STEPS [JOBS=3] [LOCAL=1]; LOCAL 1: each thread builds (and so
// first touches) its own simulation, 0: the calling thread builds both. Prints one JSON line,
// particle-steps/s of the two simulations together.
#include "engine/core/team.hpp"
#include "ensemble/commands/bench.hpp"
#include "ensemble/io/packing.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_independent PACKING STEPS [JOBS=3] [LOCAL=1]\n");
    return 2;
  }
  const sdem::Packing pk = sdem::read_packing_file(argv[1]);
  const long steps = std::atol(argv[2]);
  const int jobs = argc > 3 ? std::atoi(argv[3]) : 3;
  const bool local = argc > 4 ? std::atoi(argv[4]) != 0 : true;
  if (steps < 1 || jobs < 1 || !pk.has_box) {
    std::fprintf(stderr, "bench_independent: STEPS and JOBS must be >= 1 and the packing needs its box line\n");
    return 2;
  }
  const sdem::BenchOptions options;  // `sdem bench`'s scenario, Hertz, one thread each
  sdem::Team team(2);
  std::unique_ptr<sdem::Simulation> sim[2];
  if (local) {
    auto build = [&](int t) { sim[t] = sdem::make_bench_simulation(pk, options); };
    team.run(build);
  } else {
    sim[0] = sdem::make_bench_simulation(pk, options);
    sim[1] = sdem::make_bench_simulation(pk, options);
  }
  auto step = [&](int t) { sim[t]->step(); };
  auto nothing = [](int) {};
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < steps; ++i) {
    team.run(step);
    for (int j = 1; j < jobs; ++j) team.run(nothing);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("{\"particles\": %zu, \"steps\": %ld, \"jobs\": %d, \"local\": %d, \"particle_steps_per_s\": %.6g}\n",
              2 * pk.radius.size(), steps, jobs, local ? 1 : 0,
              2.0 * static_cast<double>(pk.radius.size()) * steps / s);
}
