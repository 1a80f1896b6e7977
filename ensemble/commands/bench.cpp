#include "ensemble/commands/bench.hpp"

#include "ensemble/commands/command.hpp"

#include "engine/core/error.hpp"
#include "engine/measure/measure.hpp"
#include "engine/simulation.hpp"
#include "ensemble/io/packing.hpp"
#include "ensemble/io/provenance.hpp"
#include "ensemble/io/text.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <numeric>

namespace sdem {

namespace {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace

Material bench_material() {
  Material m;
  m.density = 2650.0;
  m.youngs_modulus = 5e9;
  m.poisson_ratio = 0.3;
  m.friction = 0.5;
  m.restitution = 0.5;
  return m;
}

ContactModel bench_model(const BenchOptions& o) {
  NormalLawParams params = default_law_params(o.law, "--law");
  if (auto* rough = std::get_if<RoughGwParams>(&params)) {  // the options of the rough law
    rough->mu = o.mu;
    rough->coefficients = parse_rough_coefficients(o.coefficients, "--coefficients");
  }
  return make_contact_model(params, false, "--law");
}

SimulationConfig bench_config(const BenchOptions& o) {
  SimulationConfig config;
  config.time_step = o.time_step;
  config.skin = o.skin;
  config.threads = o.threads;
  config.local_damping = o.local_damping;
  config.track_overlap = false;
  return config;
}

std::unique_ptr<Simulation> make_bench_simulation(const Packing& pk, const BenchOptions& o) {
  const Material m = bench_material();
  Particles particles;
  particles.reserve(pk.radius.size());
  for (std::size_t i = 0; i < pk.radius.size(); ++i) {
    particles.add(pk.id[i], pk.position[i], pk.radius[i], m.density, 0, o.sigma_r * pk.radius[i]);
    particles.velocity.back() = pk.velocity[i];
  }
  auto sim = std::make_unique<Simulation>(std::move(particles), periodic_cell(pk), std::vector<Material>{m},
                                          bench_model(o), bench_config(o));
  sim->compute_forces();
  return sim;
}

BenchResult run_bench(const BenchOptions& o) {
  if (o.steps == 0 || o.steps > 1000000000) throw InputError("--steps: must be in [1, 1e9]");
  if (o.threads < 1) throw InputError("--threads: must be >= 1");
  if (!(o.sigma_r >= 0.0)) throw InputError("--sigma-r: must be >= 0");
  if (!(o.local_damping >= 0.0 && o.local_damping < 1.0)) throw InputError("--local-damping: must be in [0, 1)");
  const Packing pk = read_packing_file(o.packing);
  if (!pk.has_box)
    throw InputError(o.packing +
                     ": no `box x0 x1 y0 y1 z0 z1` on a comment line; the benchmark "
                     "needs the periodic cell");
  const std::unique_ptr<Simulation> made = make_bench_simulation(pk, o);
  Simulation& sim = *made;

  BenchResult r;
  r.options = o;
  r.particles = sim.particles().size();
  r.pairs_start = sim.pair_contacts().size();
  r.contacts_start = sim.pair_contacts().active();
  r.kinetic_energy_start = kinetic_energy(sim.state());
  r.skin = sim.skin();
  const std::uint64_t rebuilds_before = sim.rebuilds();

  const auto t0 = std::chrono::steady_clock::now();
  sim.run(o.steps);
  const auto t1 = std::chrono::steady_clock::now();

  r.wall_s = std::chrono::duration<double>(t1 - t0).count();
  r.particle_steps_per_s = static_cast<double>(r.particles) * static_cast<double>(o.steps) / r.wall_s;
  r.contacts_end = sim.pair_contacts().active();
  r.rebuilds = sim.rebuilds() - rebuilds_before;
  r.kinetic_energy_end = kinetic_energy(sim.state());
  r.peak_rss_mb = peak_rss_mb();
  if (!o.write_packing.empty()) {
    // The final state, in id order, with what made it (velocities kept; no contact history).
    const Particles& p = sim.particles();
    std::vector<std::size_t> order(p.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
    Packing out;
    out.box = pk.box;
    out.has_box = out.has_velocity = true;
    for (std::size_t i : order) {
      out.id.push_back(p.id[i]);
      out.position.push_back(p.position[i]);
      out.radius.push_back(p.radius[i]);
      out.velocity.push_back(p.velocity[i]);
    }
    char what[640];
    std::snprintf(what, sizeof what,
                  "%s after %llu steps of `sdem bench` (%s): law %s, sigma_r %g, mu %g, dt %g s, local damping %g; "
                  "N=%zu periodic, contacts %zu in reach, kinetic energy %.6g J; no contact history",
                  o.packing.c_str(), static_cast<unsigned long long>(o.steps), version_line().c_str(), o.law.c_str(),
                  o.sigma_r, o.mu, o.time_step, o.local_damping, p.size(), r.contacts_end, r.kinetic_energy_end);
    write_file_whole(o.write_packing, format_packing(out, what));
  }
  return r;
}

nlohmann::json to_json(const BenchResult& r) {
  return {{"packing", r.options.packing},
          {"law", r.options.law},
          {"sigma_r", r.options.sigma_r},
          {"mu", r.options.mu},
          {"particles", r.particles},
          {"steps", r.options.steps},
          {"threads", r.options.threads},
          {"time_step", r.options.time_step},
          {"skin", r.skin},
          {"wall_s", r.wall_s},
          {"particle_steps_per_s", r.particle_steps_per_s},
          {"pairs_start", r.pairs_start},
          {"contacts_start", r.contacts_start},
          {"contacts_end", r.contacts_end},
          {"rebuilds", r.rebuilds},
          {"kinetic_energy_start", r.kinetic_energy_start},
          {"kinetic_energy_end", r.kinetic_energy_end},
          {"local_damping", r.options.local_damping},
          {"peak_rss_mb", r.peak_rss_mb}};
}

}  // namespace sdem

namespace sdem::cli {
namespace {

void print_bench(const BenchResult& r) {
  std::printf("sdem bench: %s\n", r.options.packing.c_str());
  std::printf(
      "  law %s, sigma_r %g, mu %g; Hertz-Mindlin, friction 0.5, e 0.5, E 5e9 Pa, nu 0.3, "
      "rho 2650 kg/m3\n",
      r.options.law.c_str(), r.options.sigma_r, r.options.mu);
  std::printf("  particles %zu, steps %llu, threads %d, dt %g s, skin %g m\n", r.particles,
              static_cast<unsigned long long>(r.options.steps), r.options.threads, r.options.time_step, r.skin);
  std::printf("  contacts start %zu, end %zu; candidate pairs at start %zu; rebuilds %llu\n", r.contacts_start,
              r.contacts_end, r.pairs_start, static_cast<unsigned long long>(r.rebuilds));
  std::printf("  kinetic energy start %.6g J, end %.6g J\n", r.kinetic_energy_start, r.kinetic_energy_end);
  std::printf("  loop %.3f s, %.4g particle-steps/s, peak memory %.1f MB\n", r.wall_s, r.particle_steps_per_s,
              r.peak_rss_mb);
}

}  // namespace

void add_bench_command(CLI::App& app, CommandContext&) {
  struct Options {
    BenchOptions bench;
    bool json = false;
  };
  auto o = std::make_shared<Options>();
  auto* b = app.add_subcommand("bench", "Run the peer benchmark scenario on a packing file");
  b->add_option("--packing", o->bench.packing, "Packing file: id x y z radius [vx vy vz]")->required();
  b->add_option("--steps", o->bench.steps, "Number of timed steps")->check(non_negative())->capture_default_str();
  b->add_option("--threads", o->bench.threads, "Worker threads")->capture_default_str();
  b->add_option("--dt", o->bench.time_step, "Time step [s]")->capture_default_str();
  b->add_option("--skin", o->bench.skin, "Verlet skin [m] (0 = engine default, r_min/4)")->capture_default_str();
  b->add_option("--law", o->bench.law, "Normal law: hertz or rough-gw")->capture_default_str();
  b->add_option("--coefficients", o->bench.coefficients, "rough-gw coefficient source: table, closed-form or gw-solver")
      ->capture_default_str();
  b->add_option("--sigma-r", o->bench.sigma_r, "Relative roughness sigma_i / r_i [-]")->capture_default_str();
  b->add_option("--mu", o->bench.mu, "Roughness parameter mu of eq. 18 [-]")->capture_default_str();
  b->add_option("--local-damping", o->bench.local_damping, "Cundall's local damping in [0, 1) (0: the peers' scenario)")
      ->capture_default_str();
  b->add_option("--write-packing", o->bench.write_packing,
                "Write the final state there as a packing file (to settle a packing for another law)");
  b->add_flag("--json", o->json, "Print one JSON object instead of text");
  b->callback([o] {
    o->bench.threads = usable_threads(o->bench.threads, "--threads", "sdem bench");
    if (!o->bench.write_packing.empty()) check_output_path(o->bench.write_packing, "--write-packing");
    const BenchResult r = run_bench(o->bench);
    if (o->json)
      std::cout << to_json(r).dump() << '\n';
    else
      print_bench(r);
  });
}

}  // namespace sdem::cli
