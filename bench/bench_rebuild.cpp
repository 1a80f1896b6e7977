// The cost of one Verlet-list rebuild on a packing (the scenario of `sdem bench`): each round
// times `repeats` force evaluations after a forced rebuild and as many without one, alternating,
// and reports the difference per rebuild. The rebuild includes what follows it in the step: the
// spheres' records packed again (docs/notes/performance-journal.md, "Issue 15, ninth part").
// Usage: bench_rebuild PACKING [law hertz|rough-gw] [sigma_r] [repeats] [rounds]
#include "engine/contact/laws.hpp"
#include "engine/simulation.hpp"
#include "ensemble/io/packing.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_rebuild PACKING [law] [sigma_r] [repeats] [rounds]\n");
    return 2;
  }
  const std::string law = argc > 2 ? argv[2] : "hertz";
  const double sigma_r = argc > 3 ? std::atof(argv[3]) : (law == "hertz" ? 0.0 : 0.005);
  const int repeats = argc > 4 ? std::atoi(argv[4]) : 20;
  const int rounds = argc > 5 ? std::atoi(argv[5]) : 9;
  const sdem::Packing pk = sdem::read_packing_file(argv[1]);
  sdem::Material m;  // the scenario of docs/PERFORMANCE.md
  m.density = 2650.0;
  m.youngs_modulus = 5e9;
  m.poisson_ratio = 0.3;
  m.friction = 0.5;
  m.restitution = 0.5;
  sdem::Particles p;
  for (std::size_t i = 0; i < pk.radius.size(); ++i)
    p.add(pk.id[i], pk.position[i], pk.radius[i], m.density, 0, sigma_r * pk.radius[i]);
  sdem::SimulationConfig c;
  c.time_step = 6e-6;
  sdem::NormalLawParams params = sdem::default_law_params(law, "law");
  if (auto* rough = std::get_if<sdem::RoughGwParams>(&params)) rough->mu = 10.0;  // as `sdem bench`
  sdem::Simulation sim(std::move(p), sdem::periodic_cell(pk), {m}, sdem::make_contact_model(params, false, "law"), c);
  sim.compute_forces();
  using clock = std::chrono::steady_clock;
  std::vector<double> per_rebuild;
  for (int round = 0; round < rounds; ++round) {
    double with = 0.0, without = 0.0;
    for (int pass = 0; pass < 2; ++pass) {
      const bool rebuild = (pass + round) % 2 == 0;
      const auto t0 = clock::now();
      for (int i = 0; i < repeats; ++i) {
        if (rebuild) sim.invalidate();
        sim.compute_forces();
      }
      (rebuild ? with : without) = std::chrono::duration<double>(clock::now() - t0).count() / repeats;
    }
    per_rebuild.push_back((with - without) * 1e3);
    std::printf("round %d: forces with a rebuild %.3f ms, without %.3f ms\n", round + 1, with * 1e3, without * 1e3);
  }
  std::sort(per_rebuild.begin(), per_rebuild.end());
  std::printf("%zu spheres, %zu pairs, law %s, sigma_r %g: one rebuild %.3f ms (median of %d; min %.3f, max %.3f)\n",
              sim.particles().size(), sim.pair_contacts().size(), law.c_str(), sigma_r,
              per_rebuild[per_rebuild.size() / 2], rounds, per_rebuild.front(), per_rebuild.back());
}
