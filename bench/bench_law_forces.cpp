// Force evaluation alone (positions fixed, no rebuilds), Hertz against rough-gw on the same
// packing, alternating, 1 thread: isolates the cost of the law from the dynamics it causes.
// Usage: bench_law_forces PACKING [repeats=1000] [sigma_r=0.005] [mu=10] [coefficients=table]
#include "engine/simulation.hpp"
#include "ensemble/io/packing.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 1000;
  const double sigma_r = argc > 3 ? std::atof(argv[3]) : 0.005, mu = argc > 4 ? std::atof(argv[4]) : 10.0;
  const sdem::RoughCoefficients source = sdem::parse_rough_coefficients(argc > 5 ? argv[5] : "table", "coefficients");
  const sdem::Packing pk = sdem::read_packing_file(argv[1]);
  std::vector<double> ratios;
  for (int round = 0; round < 7; ++round) {
    double t[2];
    for (int law = 0; law < 2; ++law) {
      sdem::Particles p;
      for (std::size_t i = 0; i < pk.radius.size(); ++i)
        p.add(pk.id[i], pk.position[i], pk.radius[i], 2650.0, 0, law == 1 ? sigma_r * pk.radius[i] : 0.0);
      sdem::Domain d;
      d.periodic = {true, true, true};
      d.length = sdem::Vec3(pk.box[1], pk.box[3], pk.box[5]);
      sdem::SimulationConfig c;
      c.time_step = 6e-6;
      sdem::Material m;
      sdem::ContactModel model;
      if (law == 1) {
        sdem::RoughGwParams rough;
        rough.mu = mu;
        rough.coefficients = source;
        model.normal = sdem::RoughGwNormal(rough);
      }
      sdem::Simulation sim(std::move(p), d, {m}, model, c);
      sim.compute_forces();
      const auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < repeats; ++i) sim.compute_forces();
      t[law] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / repeats;
    }
    ratios.push_back(t[1] / t[0]);
    std::printf("round %d: hertz %.1f us, rough-gw %.1f us, ratio %.3f\n", round + 1, t[0] * 1e6, t[1] * 1e6,
                t[1] / t[0]);
  }
  std::sort(ratios.begin(), ratios.end());
  std::printf("median ratio of the force evaluation, rough-gw / hertz: %.3f\n", ratios[ratios.size() / 2]);
}
