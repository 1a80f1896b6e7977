#pragma once
/// `sdem bench`: the peer benchmark of docs/PERFORMANCE.md on a packing file.
#include "engine/simulation.hpp"
#include "ensemble/io/packing.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>

namespace sdem {

struct BenchOptions {
  std::string packing;  ///< packing file (id x y z radius [vx vy vz])
  std::uint64_t steps = 5000;
  int threads = 1;
  double time_step = 6e-6;    ///< [s]
  double skin = 0.0;          ///< Verlet skin [m]; 0 = the engine's default
  std::string law = "hertz";  ///< normal law
  double sigma_r = 0.0;       ///< relative roughness sigma_i / r_i [-] (rough-gw)
  double mu = 10.0;           ///< mu of eq. 18 [-] (rough-gw)
  std::string coefficients = "table";
  double local_damping = 0.0;  ///< Cundall's local damping [-] (0: the peers' scenario)
  std::string write_packing;   ///< if set, the final state is written there as a packing file
};

struct BenchResult {
  BenchOptions options;
  std::size_t particles = 0;
  std::size_t pairs_start = 0;     ///< candidate pairs in the Verlet list at start
  std::size_t contacts_start = 0;  ///< pairs inside the law's reach at step 0
  std::size_t contacts_end = 0;
  std::uint64_t rebuilds = 0;  ///< neighbour-list rebuilds inside the timed loop
  double wall_s = 0.0;         ///< time of the timed loop [s]
  double particle_steps_per_s = 0.0;
  double kinetic_energy_start = 0.0;  ///< [J]
  double kinetic_energy_end = 0.0;    ///< [J]
  double skin = 0.0;                  ///< [m]
  double peak_rss_mb = 0.0;           ///< peak resident memory of the process [MB]
};

/// The scenario of docs/PERFORMANCE.md, "The benchmark scenario", for `sdem bench` and the
/// benchmark programs in bench/: the material, the contact model of the options' law, and the
/// run settings (time step, skin, threads, local damping; no overlap guard, as in the peers' runs).
Material bench_material();
ContactModel bench_model(const BenchOptions& options);
SimulationConfig bench_config(const BenchOptions& options);
/// The scenario on a packing with its periodic cell (pk.has_box): its spheres, radii and
/// velocities, sigma = sigma_r r, forces computed (the state before the first step).
std::unique_ptr<Simulation> make_bench_simulation(const Packing& pk, const BenchOptions& options);

BenchResult run_bench(const BenchOptions& options);
nlohmann::json to_json(const BenchResult& r);

}  // namespace sdem
