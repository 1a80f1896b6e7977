// Times the force evaluation alone (pair kernel + gather, positions fixed) for 1 and 2 threads.
// Usage: bench_phases PACKING [repeats]
#include "engine/simulation.hpp"
#include "ensemble/io/packing.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  if (argc < 2) return 2;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 1000;
  const sdem::Packing pk = sdem::read_packing_file(argv[1]);
  for (int round = 0; round < 8; ++round) {
    const int threads = 1 + round % 2;
    const bool reorder = (round / 2) % 2 == 0;
    sdem::Particles p;
    for (std::size_t i = 0; i < pk.radius.size(); ++i) p.add(pk.id[i], pk.position[i], pk.radius[i], 2650.0);
    sdem::Domain d;
    d.periodic = {true, true, true};
    d.length = sdem::Vec3(pk.box[1], pk.box[3], pk.box[5]);
    sdem::SimulationConfig c;
    c.time_step = 6e-6;
    c.threads = threads;
    c.reorder = reorder;
    sdem::Simulation sim(std::move(p), d, {sdem::Material{}}, sdem::ContactModel{}, c);
    sim.compute_forces();
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < repeats; ++i) sim.compute_forces();
    const auto t1 = std::chrono::steady_clock::now();
    const auto t2 = std::chrono::steady_clock::now();
    sim.run(repeats);
    const auto t3 = std::chrono::steady_clock::now();
    std::printf("reorder %d threads %d: forces %.1f us, full step %.1f us\n", reorder, threads,
                std::chrono::duration<double>(t1 - t0).count() / repeats * 1e6,
                std::chrono::duration<double>(t3 - t2).count() / repeats * 1e6);
  }
}
