#include "ensemble/cli/app.hpp"

#include "engine/core/error.hpp"
#include "ensemble/bench/bench.hpp"
#include "ensemble/demo/demo.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/law/gw_commands.hpp"
#include "ensemble/law/law_curve.hpp"
#include "ensemble/report/report.hpp"
#include "ensemble/run/ensemble.hpp"
#include "ensemble/run/provenance.hpp"
#include "ensemble/run/realisation.hpp"
#include "ensemble/stats/bands.hpp"
#include "ensemble/stats/compare.hpp"
#include "ensemble/stats/plot.hpp"
#include "ensemble/stats/stopping.hpp"
#include "ensemble/stats/summary.hpp"
#include "ensemble/store/merge.hpp"

#include <filesystem>
#include "ensemble/study/reader.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <fstream>
#include <optional>
#include <tuple>
#include <utility>

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <signal.h>
#include <unistd.h>
#include <iostream>

namespace sdem::cli {
namespace {

std::atomic<bool> g_interrupt{false};

extern "C" void on_interrupt(int sig) {
  // A second signal ends the process at once; the first asks for checkpoints (a lock-free
  // atomic: safe in a signal handler).
  if (g_interrupt.exchange(true)) ::_exit(128 + sig);
}

// SIGTERM (Slurm's time limit, kill) and SIGINT (Ctrl-C) set the flag that makes running
// realisations save a checkpoint and stop.
const std::atomic<bool>* install_interrupt_handler() {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  return &g_interrupt;
}

}  // namespace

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

void check_output_path(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
  if (path.empty()) throw InputError(option + ": give a file path");
  const fs::path p(path);
  if (fs::is_directory(p)) throw InputError(option + ": " + path + " is a directory; give a file path");
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir))
    throw InputError(option + ": the directory " + dir.string() + " does not exist; create it first");
  if (::access(dir.c_str(), W_OK) != 0)
    throw InputError(option + ": cannot write into " + dir.string() + ": " + std::strerror(errno));
}

std::pair<int, int> shard_from_slurm() {
  // A Slurm job array (sbatch --array=A-B): task K of N is SLURM_ARRAY_TASK_ID - MIN of COUNT.
  // Only contiguous arrays of step 1 map onto 0..N-1 one to one.
  const auto variable = [](const char* name) {
    const char* v = std::getenv(name);
    if (!v || !*v)
      throw InputError(std::string("--shard auto: ") + name +
                       " is not set: run it as a task of a Slurm job array (sbatch --array=0-N), or give --shard K/N");
    const std::string t = v;
    if (t.size() > 7 || !std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw InputError(std::string("--shard auto: ") + name + " = \"" + t + "\" is not a whole number");
    return std::stoi(t);
  };
  const int id = variable("SLURM_ARRAY_TASK_ID"), min = variable("SLURM_ARRAY_TASK_MIN"),
            max = variable("SLURM_ARRAY_TASK_MAX"), count = variable("SLURM_ARRAY_TASK_COUNT"),
            step = variable("SLURM_ARRAY_TASK_STEP");
  if (step != 1)
    throw InputError("--shard auto: the job array has step " + std::to_string(step) +
                     " (SLURM_ARRAY_TASK_STEP); submit --array=0-" + std::to_string(count - 1) +
                     " (step 1), or give --shard K/N");
  if (count < 1 || max - min + 1 != count || id < min || id > max)
    throw InputError("--shard auto: the job array is not one contiguous range (SLURM_ARRAY_TASK_MIN " +
                     std::to_string(min) + ", MAX " + std::to_string(max) + ", COUNT " + std::to_string(count) +
                     "); submit --array=0-N, or give --shard K/N");
  return {id - min, count};
}

std::pair<int, int> parse_shard(const std::string& text) {
  if (text == "auto") return shard_from_slurm();
  // Whole tokens only: K and N decimal, 0 <= K < N <= 1e6.
  const auto bad = [&] {
    return InputError("--shard: must be K/N with whole numbers 0 <= K < N <= 1000000, e.g. 0/4 (got \"" + text + "\")");
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size() ||
      text.find('/', slash + 1) != std::string::npos)
    throw bad();
  const auto number = [&](const std::string& t) {
    if (t.empty() || t.size() > 7 || !std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw bad();
    return std::stoi(t);
  };
  const int k = number(text.substr(0, slash)), n = number(text.substr(slash + 1));
  if (n < 1 || n > 1'000'000 || k >= n) throw bad();
  return {k, n};
}

int run(int argc, char** argv) {
  CLI::App app{
      "sdem: Monte Carlo stochastic-DEM ensembles of rough spheres.\n"
      "Exit codes: 0 ok, 1 runtime failure, 2 bad input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_line(), "The version, git commit, compiler and build flags");

  BenchOptions bench;
  bool bench_json = false;
  auto* b = app.add_subcommand("bench", "Run the peer benchmark scenario on a packing file");
  b->add_option("--packing", bench.packing, "Packing file: id x y z radius [vx vy vz]")->required();
  b->add_option("--steps", bench.steps, "Number of timed steps")->capture_default_str();
  b->add_option("--threads", bench.threads, "Worker threads")->capture_default_str();
  b->add_option("--dt", bench.time_step, "Time step [s]")->capture_default_str();
  b->add_option("--skin", bench.skin, "Verlet skin [m] (0 = engine default, r_min/4)")->capture_default_str();
  b->add_option("--law", bench.law, "Normal law: hertz or rough-gw")->capture_default_str();
  b->add_option("--coefficients", bench.coefficients, "rough-gw coefficient source: table, closed-form or gw-solver")
      ->capture_default_str();
  b->add_option("--sigma-r", bench.sigma_r, "Relative roughness sigma_i / r_i [-]")->capture_default_str();
  b->add_option("--mu", bench.mu, "Roughness parameter mu of eq. 18 [-]")->capture_default_str();
  b->add_option("--local-damping", bench.local_damping, "Cundall's local damping in [0, 1) (0: the peers' scenario)")
      ->capture_default_str();
  b->add_option("--write-packing", bench.write_packing,
                "Write the final state there as a packing file (to settle a packing for another law)");
  b->add_flag("--json", bench_json, "Print one JSON object instead of text");

  DemoOptions demo;
  auto* d = app.add_subcommand("demo", "One engine run: isotropic compression in a box of servo walls");
  d->add_option("--out", demo.out_dir, "Output directory (demo.csv, demo.png)")->capture_default_str();
  d->add_option("--particles", demo.particles, "Number of spheres")->capture_default_str();
  d->add_option("--stress", demo.target_stress, "Target isotropic stress [Pa]")->capture_default_str();
  d->add_option("--seed", demo.seed, "Random seed")->capture_default_str();
  d->add_option("--threads", demo.threads, "Worker threads")->capture_default_str();
  bool no_plot = false;
  d->add_flag("--no-plot", no_plot, "Do not call gnuplot");

  LawCurveOptions law;
  auto* l = app.add_subcommand("law", "Print the rough-gw normal law (eq. 43) as CSV: overlap,force,stiffness,case");
  l->add_option("--mu", law.mu, "Roughness parameter mu of eq. 18, in [1, 50] ([0.5, 100] for gw-solver) [-]")
      ->capture_default_str();
  l->add_option("--sigma", law.sigma, "Roughness sigma of the pair, eq. 8 [m]")->required();
  l->add_option("--radius", law.radius, "Effective radius R* [m]")->required();
  l->add_option("--modulus", law.modulus, "Effective modulus E* [Pa]")->required();
  l->add_option("--coefficients", law.coefficients, "Coefficient source: table, closed-form or gw-solver")
      ->capture_default_str();
  auto* from = l->add_option("--from", law.from, "First overlap [m], negative for a gap (default -3.5 sigma)");
  auto* to = l->add_option("--to", law.to, "Last overlap [m] (default 3 sigma)");
  l->add_option("--points", law.points, "Number of points")->capture_default_str();

  std::string study_path;
  GwOptions gwo;
  auto* g = app.add_subcommand("gw",
                               "Solve the Greenwood-Williamson rough-sphere model once: P* (eq. 43 "
                               "normalisation), or the pressure and deformation profile");
  g->add_option("--model", gwo.model, "modified (eqs. 21-35) or classic (eqs. 13-17)")->capture_default_str();
  g->add_option("--mu", gwo.mu, "Roughness parameter mu of eq. 18, > 0 [-]")->required();
  g->add_option("--alpha-prime", gwo.alpha_prime, "delta / sigma (eq. 19), >= -3 [-]")->required();
  g->add_flag("--profile", gwo.profile, "CSV of r*, p*, w* (Hertz and rough parts), in the P* normalisation's units");
  g->add_flag("--json", gwo.json, "One JSON object: p_star, normalisation, iterations, residual, ...");
  g->add_option("--cells", gwo.cells, "Annuli of the radial grid")->capture_default_str();
  g->add_option("--extent", gwo.extent, "The grid ends where the gap reaches this [sigma]")->capture_default_str();

  GwTableOptions gwt;
  auto* gt = app.add_subcommand("gw-table",
                                "Tabulate the modified model's P*(alpha', mu) for the rough-gw law's "
                                "gw-solver coefficient source");
  gt->add_option("--mu-min", gwt.grid.mu_min, "Smallest mu [-]")->capture_default_str();
  gt->add_option("--mu-max", gwt.grid.mu_max, "Largest mu [-]")->capture_default_str();
  gt->add_option("--mu-points", gwt.grid.mu_points, "Log-spaced mu nodes")->capture_default_str();
  gt->add_option("--mu", gwt.grid.mu_list,
                 "Explicit mu nodes instead, comma-separated (e.g. the paper's 1,2,4,10,20,35,50)")
      ->delimiter(',');
  gt->add_option("--points", gwt.grid.points, "alpha' nodes on [-3, 1]")->capture_default_str();
  gt->add_option("--case1-points", gwt.grid.case1_points, "M: case I nodes alpha = j / M")->capture_default_str();
  gt->add_option("--cells", gwt.cells, "Annuli of the solver's radial grid")->capture_default_str();
  gt->add_option("--threads", gwt.threads, "Worker threads (the table does not depend on them)")->capture_default_str();
  gt->add_option("--out", gwt.out, "Table file to write")->required();
  gt->add_flag("--quiet", gwt.quiet, "No progress on stderr");

  auto* v = app.add_subcommand("validate", "Check a study file (every error at once) without running it");
  v->add_option("STUDY", study_path, "Study JSON file")->required();

  std::string run_path, csv_path, shard_text;
  int run_case = 0, run_replicate = 0;
  EnsembleOptions ens;
  auto* r = app.add_subcommand("run",
                               "Run every realisation of every case of a study into its SQLite database "
                               "(resumable); with --case/--replicate, one realisation without a database");
  r->add_option("STUDY", run_path, "Study JSON file")->required();
  r->add_option("--db", ens.database, "Database (default: the study's `database`)");
  r->add_option("--threads", ens.threads, "Realisations run at once (0 = all cores)")->capture_default_str();
  r->add_option("--shard", shard_text,
                "K/N: run this machine's share of the realisations into its own database; auto: K and N of "
                "the Slurm job array task (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN, SLURM_ARRAY_TASK_COUNT)");
  r->add_flag("--quiet", ens.quiet, "No progress on stderr");
  r->add_flag("--new", ens.start_new, "Replace an existing database (and remove its checkpoints)");
  r->add_option("--checkpoint-every", ens.checkpoint_every,
                "Seconds between checkpoints of each running realisation (0: only on SIGTERM/SIGINT)")
      ->capture_default_str();
  auto* rc = r->add_option("--case", run_case, "Single mode: case index of the sweep");
  auto* rr = r->add_option("--replicate", run_replicate, "Single mode: replicate index");
  r->add_option("--csv", csv_path, "Single mode: write the records to this CSV file");

  std::string summary_db, summary_format = "table";
  auto* su =
      app.add_subcommand("summary", "Per case: realisations done / failed, and mean, sd, 95 % CI of each scalar");
  su->add_option("--db", summary_db, "Result database")->required();
  su->add_option("--format", summary_format, "table, csv or json")->capture_default_str();

  std::string bands_db, bands_quantity, bands_kind = "mean", bands_format = "csv";
  double bands_level = 0.95;
  int bands_stage = -1;
  auto* bd = app.add_subcommand("bands",
                                "Confidence bands of a quantity along axial strain, per case and stage "
                                "(CSV: case,stage,x,n,mean,sd,lower,upper; docs/STATISTICS.md)");
  bd->add_option("--db", bands_db, "Result database")->required();
  bd->add_option("--quantity", bands_quantity, "Quantity, e.g. porosity, mean_stress, case_III_share")->required();
  bd->add_option("--level", bands_level, "Confidence level")->capture_default_str();
  bd->add_option("--kind", bands_kind,
                 "mean (t-interval of the mean), prediction (a new specimen), simultaneous "
                 "(covers the whole curve of a stage: Euler-characteristic or Bonferroni t)")
      ->capture_default_str();
  bd->add_option("--format", bands_format, "csv or json")->capture_default_str();
  auto* bd_stage =
      bd->add_option("--stage", bands_stage, "Only this stage (index in the study's stages, 0 = isotropic)");

  std::string plot_db, plot_quantity, plot_out, plot_kind = "mean";
  double plot_level = 0.95;
  auto* pl = app.add_subcommand(
      "plot", "Band plot of a quantity along axial strain (gnuplot PNG): mean line and shaded band per case");
  pl->add_option("--db", plot_db, "Result database")->required();
  pl->add_option("--quantity", plot_quantity, "Quantity")->required();
  pl->add_option("--out", plot_out, "Output PNG")->required();
  pl->add_option("--level", plot_level, "Confidence level")->capture_default_str();
  pl->add_option("--kind", plot_kind, "mean, prediction or simultaneous")->capture_default_str();

  std::string merge_out;
  std::vector<std::string> merge_in;
  auto* mg = app.add_subcommand("merge", "Combine shard databases of one study (never duplicating)");
  mg->add_option("OUT", merge_out, "Output database (created, or extended if it holds the same study)")->required();
  mg->add_option("IN", merge_in, "Shard databases")->required();

  PlanOptions plan;
  auto* pn = app.add_subcommand("plan",
                                "From a pilot database: per case the realisations a target half-width needs "
                                "and the CPU time they cost");
  pn->add_option("--db", plan.database, "Pilot result database")->required();
  pn->add_option("--quantity", plan.quantity, "A scalar or a recorded quantity (every loading-stage grid point)")
      ->required();
  auto* pn_abs = pn->add_option("--half-width", plan.half_width, "Target half-width, in the quantity's unit");
  auto* pn_rel = pn->add_option("--relative-half-width", plan.relative_half_width,
                                "Target half-width as a fraction of the largest |mean|");
  pn_abs->excludes(pn_rel);
  pn->add_option("--kind", plan.kind, "mean or simultaneous")->capture_default_str();
  pn->add_option("--level", plan.level, "Confidence level")->capture_default_str();
  pn->add_option("--format", plan.format, "table or json")->capture_default_str();

  std::string cmp_db, cmp_quantity;
  std::vector<int> cmp_cases;
  double cmp_level = 0.95;
  auto* cm = app.add_subcommand(
      "compare", "Paired differences B - A between two cases over the same replicates, with their interval");
  cm->add_option("--db", cmp_db, "Result database")->required();
  cm->add_option("--quantity", cmp_quantity, "A recorded quantity (per grid point) or a scalar")->required();
  cm->add_option("--case", cmp_cases, "Case A, then case B")->required()->expected(2);
  cm->add_option("--level", cmp_level, "Confidence level")->capture_default_str();

  ReportOptions report;
  std::string report_kind = "mean";
  auto* rp = app.add_subcommand("report",
                                "One self-contained HTML page of a database: study, provenance, summary, band plots "
                                "(SVG), case shares, delta/sigma histograms, paired comparisons");
  rp->add_option("--db", report.database, "Result database")->required();
  rp->add_option("--out", report.out, "HTML file to write")->required();
  rp->add_option("--quantity", report.quantities,
                 "Band plots of these recorded quantities only (repeat the option; default: every one recorded)");
  rp->add_option("--level", report.level, "Confidence level")->capture_default_str();
  rp->add_option("--kind", report_kind, "mean, prediction or simultaneous")->capture_default_str();
  rp->add_option("--threads", report.threads, "gnuplot processes at once (0 = all cores)")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (b->parsed()) {
      const BenchResult r = run_bench(bench);
      if (bench_json)
        std::cout << to_json(r).dump() << '\n';
      else
        print_bench(r);
      return kExitOk;
    }
    if (v->parsed()) {
      std::vector<StudyCase> cases;
      const StudySpec spec = read_study_file(study_path, &cases);
      if (spec.stopping)
        std::printf("%s: ok, %zu case(s) x %d to %d realisation(s) (stopping rule on %s), %zu stage(s)\n",
                    study_path.c_str(), cases.size(), spec.realisations, spec.stopping->max_realisations,
                    spec.stopping->quantity.c_str(), spec.stages.size());
      else
        std::printf("%s: ok, %zu case(s) x %d realisation(s), %zu stage(s)\n", study_path.c_str(), cases.size(),
                    spec.realisations, spec.stages.size());
      return kExitOk;
    }
    if (mg->parsed()) {
      const MergeOutcome m = merge_databases(merge_out, merge_in, command_line(argc, argv));
      std::printf("%s: %d realisation(s) added, %d already there\n", merge_out.c_str(), m.added, m.duplicates);
      return kExitOk;
    }
    if (cm->parsed()) {
      write_comparison(cmp_db, cmp_quantity, cmp_cases.at(0), cmp_cases.at(1), cmp_level, std::cout);
      return kExitOk;
    }
    if (bd->parsed()) {
      if (bands_format != "csv" && bands_format != "json")
        throw InputError("--format: must be csv or json (got " + bands_format + ")");
      const auto stage = bd_stage->count() ? std::optional<int>(bands_stage) : std::nullopt;
      const BandSet bands = compute_bands(bands_db, bands_quantity, bands_level, parse_band_kind(bands_kind), stage);
      write_bands(bands, bands_format, std::cout, std::cerr);
      return kExitOk;
    }
    if (pn->parsed()) {
      if (pn_abs->count() + pn_rel->count() != 1)
        throw InputError("plan: give --half-width H or --relative-half-width R");
      write_plan(plan, std::cout);
      return kExitOk;
    }
    if (pl->parsed()) {
      check_output_path(plot_out, "--out");
      const BandSet bands = compute_bands(plot_db, plot_quantity, plot_level, parse_band_kind(plot_kind));
      for (const std::string& w : band_warnings(bands)) std::cerr << "sdem: warning: " << w << '\n';
      write_band_plot(bands, plot_out);
      std::printf("plot: %s\n", plot_out.c_str());
      return kExitOk;
    }
    if (rp->parsed()) {
      check_output_path(report.out, "--out");
      report.kind = parse_band_kind(report_kind);
      const ReportOutcome res = write_report(report);
      std::printf("report: %s (%d plots, %d tables)\n", report.out.c_str(), res.plots, res.tables);
      return kExitOk;
    }
    if (su->parsed()) {
      write_summary(summary_db, summary_format, std::cout, std::cerr);
      return kExitOk;
    }
    if (r->parsed() && rc->count() == 0 && rr->count() == 0) {
      ens.study = run_path;
      ens.command = command_line(argc, argv);
      if (!shard_text.empty()) std::tie(ens.shard, ens.shards) = parse_shard(shard_text);
      ens.interrupt = install_interrupt_handler();
      const EnsembleOutcome res = run_ensemble(ens);
      if (res.exit_status == kExitInterrupted) {
        std::fprintf(stderr,
                     "sdem run: interrupted: %d done, %d failed, %d stopped with a checkpoint; run the same "
                     "command again to resume\n",
                     res.done, res.failed, res.interrupted);
        return kExitInterrupted;
      }
      if (res.resumed > 0 && !ens.quiet)
        std::fprintf(stderr, "sdem run: %d realisation(s) resumed from checkpoints\n", res.resumed);
      if (!ens.quiet)
        std::fprintf(stderr, "sdem run: %d done, %d failed, %d already there%s; %.1f s (writing %.2f s)\n", res.done,
                     res.failed, res.skipped,
                     res.discarded > 0 ? (", " + std::to_string(res.discarded) +
                                          " discarded (finished after their case "
                                          "had stopped)")
                                             .c_str()
                                       : "",
                     res.seconds, res.write_seconds);
      return res.exit_status;
    }
    if (r->parsed()) {
      std::vector<StudyCase> cases;
      const StudySpec spec = read_study_file(run_path, &cases);
      if (run_case < 0 || run_case >= static_cast<int>(cases.size()))
        throw InputError("--case: must be in [0, " + std::to_string(cases.size() - 1) + "]");
      if (!csv_path.empty()) check_output_path(csv_path, "--csv");
      const int replicates = spec.stopping ? spec.stopping->max_realisations : spec.realisations;
      if (run_replicate < 0 || run_replicate >= replicates)
        throw InputError("--replicate: must be in [0, " + std::to_string(replicates - 1) + "]");
      std::printf("%s: case %d %s, replicate %d\n", run_path.c_str(), run_case,
                  cases[run_case].parameters.dump().c_str(), run_replicate);
      std::printf("%-10s %8s %9s %9s %11s %11s %11s %8s %6s %6s %6s %6s %9s %7s\n", "stage", "eps_a", "eps_a_act",
                  "eps_v", "s_xx[Pa]", "s_yy[Pa]", "s_zz[Pa]", "porosity", "Z", "I", "II", "III", "inertial",
                  "overlap");
      const RealisationResult res =
          run_realisation(cases[run_case].spec, spec.seed, run_case, run_replicate, [](const LabRecord& x) {
            std::printf("%-10s %8.4f %9.5f %9.5f %11.4g %11.4g %11.4g %8.4f %6.3f %6.3f %6.3f %6.3f %9.2e %7.4f\n",
                        x.stage.c_str(), x.nominal_strain, x.axial_strain, x.volumetric_strain, x.stress_contacts(0, 0),
                        x.stress_contacts(1, 1), x.stress_contacts(2, 2), x.porosity, x.coordination.mean,
                        x.cases.share[0], x.cases.share[1], x.cases.share[2], x.inertial_number, x.largest_overlap);
            std::fflush(stdout);
          });
      std::printf("done in %.1f s; peak overlap %.4f of the smaller radius\n", res.seconds, res.peak_overlap);
      if (!csv_path.empty()) {
        write_file_whole(csv_path, records_csv(res.records));
        std::printf("records: %s\n", csv_path.c_str());
      }
      return kExitOk;
    }
    if (g->parsed()) {
      write_gw(gwo, std::cout);
      return kExitOk;
    }
    if (gt->parsed()) {
      write_gw_table(gwt);
      return kExitOk;
    }
    if (l->parsed()) {
      law.has_from = from->count() > 0;
      law.has_to = to->count() > 0;
      write_law_curve(law, std::cout);
      return kExitOk;
    }
    if (d->parsed()) {
      demo.plot = !no_plot;
      return run_demo(demo) == 0 ? kExitOk : kExitFailure;
    }
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.find('\n') == std::string::npos) {
      std::cerr << "sdem: error: " << what << '\n';
    } else {  // several problems: one per line
      std::cerr << "sdem: error: " << std::count(what.begin(), what.end(), '\n') + 1 << " problems:\n  ";
      for (char c : what) {
        std::cerr << c;
        if (c == '\n') std::cerr << "  ";
      }
      std::cerr << '\n';
    }
    return kExitBadInput;
  } catch (const Interrupted& e) {
    std::cerr << "sdem: interrupted: " << e.what() << '\n';
    return kExitInterrupted;
  } catch (const RunFailure& e) {
    std::cerr << "sdem: run failed: " << e.what() << '\n';
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "sdem: failed: " << e.what() << '\n';
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace sdem::cli
