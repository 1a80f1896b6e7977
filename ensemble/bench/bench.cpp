#include "ensemble/bench/bench.hpp"

#include "engine/core/error.hpp"
#include "engine/measure/measure.hpp"
#include "engine/simulation.hpp"
#include "ensemble/io/packing.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/run/provenance.hpp"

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
  if (o.steps == 0) throw InputError("--steps: must be > 0");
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
