// Cost per particle-step versus system size: the dense benchmark packing tiled n x n x n times
// (an exact periodic copy, so every size is the same jammed state), same physics as `sdem bench`.
// A tiling is N (N x N x N) or AxBxC (A copies along x, B along y, C along z): the threads' ranges
// are cut across z (the spheres are sorted by cell, z slowest), so 1x1x8 and 8x1x1 have the same
// spheres and an 8 times different cut between the threads (docs/notes/performance-journal.md, "Issue 15, twelfth
// part"). Usage: bench_scale PACKING STEPS THREADS TILING... ; prints one JSON line per tiling.
#include "engine/simulation.hpp"
#include "ensemble/commands/bench.hpp"
#include "ensemble/io/packing.hpp"

#include <sys/resource.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

// "N" -> {N, N, N}; "AxBxC" -> {A, B, C}; anything else (or a count below 1) -> nothing.
bool parse_tiling(const std::string& text, std::array<int, 3>& tiles) {
  int a = 0, b = 0, c = 0, used = 0;
  if (std::sscanf(text.c_str(), "%dx%dx%d%n", &a, &b, &c, &used) == 3 && used == static_cast<int>(text.size()))
    tiles = {a, b, c};
  else if (std::sscanf(text.c_str(), "%d%n", &a, &used) == 1 && used == static_cast<int>(text.size()))
    tiles = {a, a, a};
  else
    return false;
  return tiles[0] > 0 && tiles[1] > 0 && tiles[2] > 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: bench_scale PACKING STEPS THREADS TILING... (TILING: N or AxBxC)\n");
    return 2;
  }
  const sdem::Packing pk = sdem::read_packing_file(argv[1]);
  const int steps = std::atoi(argv[2]), threads = std::atoi(argv[3]);
  sdem::BenchOptions options;  // `sdem bench`'s scenario, Hertz
  options.threads = threads;
  const sdem::Material m = sdem::bench_material();
  for (int arg = 4; arg < argc; ++arg) {
    std::array<int, 3> t{};
    if (!parse_tiling(argv[arg], t)) {
      std::fprintf(stderr, "bench_scale: tiling `%s`: give N (N x N x N copies) or AxBxC, each at least 1\n",
                   argv[arg]);
      return 2;
    }
    const sdem::Vec3 l(pk.box[1] - pk.box[0], pk.box[3] - pk.box[2], pk.box[5] - pk.box[4]);
    sdem::Particles p;
    p.reserve(pk.radius.size() * t[0] * t[1] * t[2]);
    sdem::Index id = 0;
    for (int i = 0; i < t[0]; ++i)
      for (int j = 0; j < t[1]; ++j)
        for (int k = 0; k < t[2]; ++k)
          for (std::size_t q = 0; q < pk.radius.size(); ++q)
            p.add(id++, pk.position[q] + sdem::Vec3(i * l[0], j * l[1], k * l[2]), pk.radius[q], m.density);
    sdem::Domain d;
    d.periodic = {true, true, true};
    d.length = sdem::Vec3(t[0] * l[0], t[1] * l[1], t[2] * l[2]);
    const std::size_t n = p.size();
    sdem::Simulation sim(std::move(p), d, {m}, sdem::bench_model(options), sdem::bench_config(options));
    sim.compute_forces();
    const auto t0 = std::chrono::steady_clock::now();
    sim.run(steps);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    std::printf(
        "{\"tiles\": \"%dx%dx%d\", \"particles\": %zu, \"steps\": %d, \"threads\": %d, \"wall_s\": %.4f, "
        "\"ns_per_particle_step\": %.2f, \"contacts\": %zu, \"peak_rss_mb_so_far\": %.1f}\n",
        t[0], t[1], t[2], n, steps, threads, s, s / (static_cast<double>(n) * steps) * 1e9,
        sim.pair_contacts().active(), u.ru_maxrss / 1024.0);
    std::fflush(stdout);
  }
}
