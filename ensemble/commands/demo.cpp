#include "ensemble/commands/demo.hpp"

#include "ensemble/commands/command.hpp"

#include "ensemble/io/provenance.hpp"

#include "ensemble/io/process.hpp"

#include "engine/core/error.hpp"
#include "engine/measure/measure.hpp"
#include "engine/simulation.hpp"
#include "ensemble/io/random_stream.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace sdem {

int run_demo(const DemoOptions& o) {
  // The demo's bounds: a one-minute illustration of the engine, not a study (a negative count
  // reaches here as a huge unsigned one).
  if (o.particles < 8 || o.particles > 100000)
    throw InputError("--particles: must be in [8, 100000] (a demo; studies run more), got " +
                     std::to_string(o.particles));
  if (!(o.target_stress > 0.0 && o.target_stress <= 1e7))
    throw InputError("--stress: must be in (0, 1e7] Pa (the demo's spheres have E = 100 MPa), got " +
                     to_text(o.target_stress));
  Material m;
  m.youngs_modulus = 1e8;  // a soft material keeps the demo's time step large
  m.poisson_ratio = 0.3;
  m.density = 2650.0;
  m.friction = 0.3;
  m.restitution = 0.5;

  // Spheres of radius 4-6 mm on a jittered cubic lattice at solid fraction ~0.2.
  RandomStream sizes(o.seed, 0, 0, StreamId::sizes), positions(o.seed, 0, 0, StreamId::positions);
  const double r_mean = 0.005, spacing = 2.0 * r_mean * 1.6;
  const int side = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(o.particles))));
  Particles particles;
  for (std::size_t i = 0; i < o.particles; ++i) {
    const int ix = static_cast<int>(i % side), iy = static_cast<int>((i / side) % side),
              iz = static_cast<int>(i / (side * side));
    const double r = r_mean * (0.8 + 0.4 * sizes.uniform());
    const double slack = 0.5 * spacing - r;
    Vec3 x((ix + 0.5) * spacing, (iy + 0.5) * spacing, (iz + 0.5) * spacing);
    for (int q = 0; q < 3; ++q) x[q] += slack * (2.0 * positions.uniform() - 1.0);
    particles.add(static_cast<Index>(i), x, r, m.density);
  }
  const double extent = side * spacing;
  Wall servo;
  servo.control = WallControl::stress;
  servo.target_stress = o.target_stress;
  servo.max_speed = 0.5;
  servo.relaxation = 0.2;
  servo.material = 1;  // frictionless walls, as in a laboratory cell
  const std::vector<Wall> walls = box_walls(Vec3::Zero(), Vec3(extent, extent, extent), servo);
  SimulationConfig config;
  config.threads = o.threads;
  config.local_damping = 0.3;
  Material wall_material = m;
  wall_material.friction = 0.0;
  Simulation sim(std::move(particles), Domain{}, {m, wall_material}, ContactModel{}, config, walls);
  sim.compute_forces();

  cli::make_output_directory(o.out_dir, "--out");
  const std::string csv_path = o.out_dir + "/demo.csv";
  std::ofstream csv(csv_path);
  if (!csv) throw InputError("--out: cannot write " + csv_path + ": " + std::strerror(errno));
  csv << "step,time_s,wall_stress_x_pa,wall_stress_y_pa,wall_stress_z_pa,contact_mean_stress_pa,"
         "porosity,coordination,unbalanced\n";
  std::printf("sdem demo: %zu spheres, six servo walls, isotropic target %.3g Pa, dt %.3g s\n", sim.particles().size(),
              o.target_stress, sim.time_step());
  std::printf("%8s %10s %11s %11s %11s %11s %9s %6s %10s\n", "step", "time[s]", "sxx[Pa]", "syy[Pa]", "szz[Pa]",
              "p_cont[Pa]", "porosity", "Z", "unbalanced");
  const std::uint64_t chunk = 100, max_steps = 200000;
  bool converged = false;
  for (std::uint64_t s = 0; s <= max_steps; s += chunk) {
    if (s > 0) sim.run(chunk);
    const Mat3 wall = boundary_stress(sim.state());
    const Mat3 cont = contact_stress(sim.state());
    const double n = porosity(sim.state());
    const Coordination z = coordination(sim.state());
    const double ub = unbalanced_force_ratio(sim.state());
    csv << sim.steps_done() << ',' << sim.time() << ',' << wall(0, 0) << ',' << wall(1, 1) << ',' << wall(2, 2) << ','
        << cont.trace() / 3.0 << ',' << n << ',' << z.mean << ',' << ub << '\n';
    if (s % 1000 == 0)
      std::printf("%8llu %10.4f %11.4g %11.4g %11.4g %11.4g %9.4f %6.3f %10.3g\n",
                  static_cast<unsigned long long>(sim.steps_done()), sim.time(), wall(0, 0), wall(1, 1), wall(2, 2),
                  cont.trace() / 3.0, n, z.mean, ub);
    bool at_target = true;
    for (int q = 0; q < 3; ++q) at_target = at_target && std::abs(wall(q, q) / o.target_stress - 1.0) < 0.01;
    if (at_target && ub < 1e-3 && s > 0) {
      converged = true;
      std::printf("%8llu %10.4f %11.4g %11.4g %11.4g %11.4g %9.4f %6.3f %10.3g\n",
                  static_cast<unsigned long long>(sim.steps_done()), sim.time(), wall(0, 0), wall(1, 1), wall(2, 2),
                  cont.trace() / 3.0, n, z.mean, ub);
      break;
    }
  }
  csv.close();
  if (!csv) throw RunFailure(csv_path + ": writing failed: " + std::strerror(errno));
  const Mat3 wall = boundary_stress(sim.state());
  const Mat3 cont = contact_stress(sim.state());
  std::printf("\nsummary: %s after %llu steps (%.3f s simulated, %llu neighbour rebuilds)\n",
              converged ? "equilibrium at the target stress" : "target NOT reached",
              static_cast<unsigned long long>(sim.steps_done()), sim.time(),
              static_cast<unsigned long long>(sim.rebuilds()));
  std::printf("  mean stress from walls %.4g Pa, from contacts %.4g Pa (difference %.2f %%)\n", wall.trace() / 3.0,
              cont.trace() / 3.0, 100.0 * (cont.trace() / wall.trace() - 1.0));
  std::printf("  porosity %.4f, coordination %.3f, unbalanced force ratio %.2e\n", porosity(sim.state()),
              coordination(sim.state()).mean, unbalanced_force_ratio(sim.state()));
  std::printf("  curves: %s\n", csv_path.c_str());
  if (o.plot) {
    const std::string png = o.out_dir + "/demo.png";
    const std::string script = o.out_dir + "/demo.gp";
    std::ofstream gp(script);
    gp << "set terminal pngcairo size 900,600\nset output " << gnuplot_quote(png) << "\n"
       << "set datafile separator ','\nset key autotitle columnhead\n"
       << "set xlabel 'time [s]'\nset ylabel 'stress [kPa]'\nset y2label 'porosity [-]'\n"
       << "set y2tics\nset ytics nomirror\nset grid\n"
       << "set title 'sdem demo: isotropic compression with six servo walls'\n"
       << "plot " << gnuplot_quote(csv_path) << " using 2:($3/1000) with lines lw 2 title '{/Symbol s}_{xx} (walls)', "
       << "'' using 2:($5/1000) with lines lw 2 title '{/Symbol s}_{zz} (walls)', "
       << "'' using 2:($6/1000) with lines lw 2 dt 2 title 'p (contacts)', "
       << "'' using 2:7 axes x1y2 with lines lw 2 title 'porosity'\n";
    gp.close();
    if (run_program({"gnuplot", script}) == 0)
      std::printf("  plot: %s\n", png.c_str());
    else
      std::printf("  plot: gnuplot failed or is missing (scripts/install-deps installs it)\n");
  }
  return converged ? 0 : 1;
}

}  // namespace sdem

namespace sdem::cli {

void add_demo_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<DemoOptions>();
  auto* d = app.add_subcommand("demo", "One engine run: isotropic compression in a box of servo walls");
  d->add_option("--out", o->out_dir, "Output directory (o->csv, o->png)")->capture_default_str();
  d->add_option("--particles", o->particles, "Number of spheres")->check(non_negative())->capture_default_str();
  d->add_option("--stress", o->target_stress, "Target isotropic stress [Pa]")->capture_default_str();
  d->add_option("--seed", o->seed, "Random seed")->check(non_negative())->capture_default_str();
  d->add_option("--threads", o->threads, "Worker threads")->capture_default_str();
  auto no_plot = std::make_shared<bool>(false);
  d->add_flag("--no-plot", *no_plot, "Do not call gnuplot");
  d->callback([o, no_plot, &ctx] {
    o->plot = !*no_plot;
    o->threads = usable_threads(o->threads, "--threads", "sdem demo");
    ctx.exit_status = run_demo(*o) == 0 ? kExitOk : kExitFailure;
  });
}

}  // namespace sdem::cli
