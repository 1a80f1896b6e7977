// sdem run: every realisation of a study into its database (resumable, sharded, interruptible),
// or with --case and --replicate one realisation, printed, without a database.
#include "ensemble/commands/command.hpp"

#include "ensemble/io/provenance.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/realisation/realisation.hpp"
#include "ensemble/scheduler/scheduler.hpp"
#include "ensemble/study/reader.hpp"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <tuple>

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

struct RunOptions {
  std::string study, csv, shard, scheduler;
  int case_index = 0, replicate = 0;
  EnsembleOptions ensemble;
};

void run_study(RunOptions& o, CommandContext& ctx) {
  o.ensemble.study = o.study;
  o.ensemble.command = command_line(ctx.argc, ctx.argv);
  if (!o.scheduler.empty() && o.shard.empty()) throw InputError("--scheduler: only with --shard auto");
  if (!o.shard.empty()) std::tie(o.ensemble.shard, o.ensemble.shards) = parse_shard(o.shard, o.scheduler);
  o.ensemble.threads = usable_threads(o.ensemble.threads, "--threads", "sdem run");
  o.ensemble.interrupt = install_interrupt_handler();
  const EnsembleOutcome res = run_ensemble(o.ensemble);
  if (res.exit_status == kExitInterrupted) {
    std::fprintf(stderr,
                 "sdem run: interrupted: %d done, %d failed, %d stopped with a checkpoint; run the same "
                 "command again to resume\n",
                 res.done, res.failed, res.interrupted);
    ctx.exit_status = kExitInterrupted;
    return;
  }
  if (res.resumed > 0 && !o.ensemble.quiet)
    std::fprintf(stderr, "sdem run: %d realisation(s) resumed from checkpoints\n", res.resumed);
  if (!o.ensemble.quiet)
    std::fprintf(stderr, "sdem run: %d done, %d failed, %d already there%s; %.1f s (writing %.2f s)\n", res.done,
                 res.failed, res.skipped,
                 res.discarded > 0 ? (", " + std::to_string(res.discarded) +
                                      " discarded (finished after their case "
                                      "had stopped)")
                                         .c_str()
                                   : "",
                 res.seconds, res.write_seconds);
  if (res.widest > 0 && !o.ensemble.quiet)
    std::fprintf(stderr, "sdem run: the last realisations ran on up to %d threads each (the idle ones lent)\n",
                 res.widest);
  ctx.exit_status = res.exit_status;
}

void run_one(const RunOptions& o) {
  std::vector<StudyCase> cases;
  const StudySpec spec = read_study_file(o.study, &cases);
  if (o.case_index < 0 || o.case_index >= static_cast<int>(cases.size()))
    throw InputError("--case: must be in [0, " + std::to_string(cases.size() - 1) + "]");
  if (!o.csv.empty()) check_output_path(o.csv, "--csv");
  const int replicates = spec.stopping ? spec.stopping->max_realisations : spec.realisations;
  if (o.replicate < 0 || o.replicate >= replicates)
    throw InputError("--replicate: must be in [0, " + std::to_string(replicates - 1) + "]");
  std::printf("%s: case %d %s, replicate %d\n", o.study.c_str(), o.case_index,
              cases[o.case_index].parameters.dump().c_str(), o.replicate);
  std::printf("%-10s %8s %9s %9s %11s %11s %11s %8s %6s %6s %6s %6s %9s %7s\n", "stage", "eps_a", "eps_a_act", "eps_v",
              "s_xx[Pa]", "s_yy[Pa]", "s_zz[Pa]", "porosity", "Z", "I", "II", "III", "inertial", "overlap");
  const RealisationResult res =
      run_realisation(cases[o.case_index].spec, spec.seed, o.case_index, o.replicate, [](const LabRecord& x) {
        std::printf("%-10s %8.4f %9.5f %9.5f %11.4g %11.4g %11.4g %8.4f %6.3f %6.3f %6.3f %6.3f %9.2e %7.4f\n",
                    x.stage.c_str(), x.nominal_strain, x.axial_strain, x.volumetric_strain, x.stress_contacts(0, 0),
                    x.stress_contacts(1, 1), x.stress_contacts(2, 2), x.porosity, x.coordination.mean, x.cases.share[0],
                    x.cases.share[1], x.cases.share[2], x.inertial_number, x.largest_overlap);
        std::fflush(stdout);
      });
  std::printf("done in %.1f s; peak overlap %.4f of the smaller radius\n", res.seconds, res.peak_overlap);
  if (!o.csv.empty()) {
    write_file_whole(o.csv, records_csv(res.records));
    std::printf("records: %s\n", o.csv.c_str());
  }
}

}  // namespace

void add_run_command(CLI::App& app, CommandContext& ctx) {
  auto o = std::make_shared<RunOptions>();
  auto* r = app.add_subcommand("run",
                               "Run every realisation of every case of a study into its SQLite database "
                               "(resumable); with --case/--replicate, one realisation without a database");
  r->add_option("STUDY", o->study, "Study JSON file")->required();
  r->add_option("--db", o->ensemble.database, "Database (default: the study's `database`)");
  r->add_option("--threads", o->ensemble.threads, "Realisations run at once (0 = all cores)")->capture_default_str();
  r->add_option("--shard", o->shard,
                "K/N: run this machine's share of the realisations into its own database; auto (or auto/N "
                "where the scheduler does not expose the count): K and N of this job array task, from Slurm, "
                "PBS, Torque, LSF, Grid Engine, Kubernetes, AWS Batch or Flux (docs/CLUSTER.md)");
  r->add_option("--scheduler", o->scheduler,
                "With --shard auto: the scheduler whose variables to read, when two schedulers' are set (slurm, "
                "pbs, torque, lsf, sge, kubernetes, aws-batch, flux)");
  r->add_flag("--quiet", o->ensemble.quiet, "No progress on stderr");
  r->add_flag("--new", o->ensemble.start_new, "Replace an existing database (and remove its checkpoints)");
  r->add_option("--checkpoint-every", o->ensemble.checkpoint_every,
                "Seconds between checkpoints of each running realisation (0: only on SIGTERM/SIGINT)")
      ->capture_default_str();
  auto* rc = r->add_option("--case", o->case_index, "Single mode: case index of the sweep");
  auto* rr = r->add_option("--replicate", o->replicate, "Single mode: replicate index");
  r->add_option("--csv", o->csv, "Single mode: write the records to this CSV file");
  r->callback([o, rc, rr, &ctx] {
    if (rc->count() == 0 && rr->count() == 0)
      run_study(*o, ctx);
    else
      run_one(*o);
  });
}

}  // namespace sdem::cli
