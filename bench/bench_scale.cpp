// Cost per particle-step versus system size: the dense benchmark packing tiled n x n x n times
// (an exact periodic copy, so every size is the same jammed state), same physics as `sdem bench`.
// Usage: bench_scale PACKING STEPS THREADS TILES... ; prints one JSON line per size.
#include "engine/simulation.hpp"
#include "ensemble/io/packing.hpp"

#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: bench_scale PACKING STEPS THREADS TILES...\n");
    return 2;
  }
  const sdem::Packing pk = sdem::read_packing_file(argv[1]);
  const int steps = std::atoi(argv[2]), threads = std::atoi(argv[3]);
  for (int arg = 4; arg < argc; ++arg) {
    const int t = std::atoi(argv[arg]);
    const sdem::Vec3 l(pk.box[1] - pk.box[0], pk.box[3] - pk.box[2], pk.box[5] - pk.box[4]);
    sdem::Particles p;
    p.reserve(pk.radius.size() * t * t * t);
    sdem::Index id = 0;
    for (int i = 0; i < t; ++i)
      for (int j = 0; j < t; ++j)
        for (int k = 0; k < t; ++k)
          for (std::size_t q = 0; q < pk.radius.size(); ++q)
            p.add(id++, pk.position[q] + sdem::Vec3(i * l[0], j * l[1], k * l[2]), pk.radius[q], 2650.0);
    sdem::Domain d;
    d.periodic = {true, true, true};
    d.length = t * l;
    sdem::SimulationConfig c;
    c.time_step = 6e-6;
    c.threads = threads;
    c.track_overlap = false;  // as `sdem bench`: no overlap guard
    sdem::Material m;
    m.youngs_modulus = 5e9;
    m.poisson_ratio = 0.3;
    m.friction = 0.5;
    m.restitution = 0.5;
    const std::size_t n = p.size();
    sdem::Simulation sim(std::move(p), d, {m}, sdem::ContactModel{}, c);
    sim.compute_forces();
    const auto t0 = std::chrono::steady_clock::now();
    sim.run(steps);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    std::printf(
        "{\"tiles\": %d, \"particles\": %zu, \"steps\": %d, \"threads\": %d, \"wall_s\": %.4f, "
        "\"ns_per_particle_step\": %.2f, \"contacts\": %zu, \"peak_rss_mb_so_far\": %.1f}\n",
        t, n, steps, threads, s, s / (static_cast<double>(n) * steps) * 1e9, sim.pair_contacts().active(),
        u.ru_maxrss / 1024.0);
    std::fflush(stdout);
  }
}
