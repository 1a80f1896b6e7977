#include "ensemble/scheduler/scheduler.hpp"

#include "engine/core/error.hpp"
#include "ensemble/realisation/checkpoint.hpp"
#include "ensemble/realisation/realisation.hpp"
#include "ensemble/stats/stopping.hpp"
#include "ensemble/store/store.hpp"
#include "ensemble/study/reader.hpp"

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <deque>
#include <exception>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>

namespace sdem {
namespace {

struct Job {  // trivial: TBB passes small trivial tokens by value
  int case_index;
  int replicate;
};

struct Outcome {
  Job job;
  std::unique_ptr<RealisationResult> result;  // null when failed or interrupted
  std::string error;
  bool interrupted = false;
  double seconds = 0.0;
};

EnsembleOutcome run_plan(const EnsembleOptions& o, const StudySpec& spec, const std::vector<StudyCase>& cases,
                         const std::string& db_path, ResultStore& store);

}  // namespace

EnsembleOutcome run_ensemble(const EnsembleOptions& o) {
  if (o.shards < 1 || o.shard < 0 || o.shard >= o.shards)
    throw InputError("--shard: must be K/N with 0 <= K < N (got " + std::to_string(o.shard) + "/" +
                     std::to_string(o.shards) + ")");
  if (o.threads < 0) throw InputError("--threads: must be >= 0 (0 = all cores)");
  std::vector<StudyCase> cases;
  const StudySpec spec = read_study_file(o.study, &cases);
  std::string db_path = o.database.empty() ? spec.database : o.database;
  if (o.shards > 1 && o.database.empty())
    db_path += ".shard" + std::to_string(o.shard) + "of" + std::to_string(o.shards);
  if (spec.stopping && o.shards > 1)
    throw InputError(
        "--shard: this study has a stopping rule (/stopping): each case stops at the first n whose band over "
        "replicates 0..n-1 meets the target, which no shard sees; run it on one machine (more --threads)");
  if (!(o.checkpoint_every >= 0.0))
    throw InputError("--checkpoint-every: must be >= 0 s (0 = checkpoints only when interrupted)");
  ResultStore store(db_path, spec, cases, o.start_new);
  // The run's row in `runs` (provenance): its end and exit status are written however it ends,
  // short of a kill (then they stay NULL).
  RunStart row;
  row.command = o.command.empty() ? "sdem run " + o.study : o.command;
  row.threads = o.threads > 0 ? o.threads : tbb::this_task_arena::max_concurrency();
  if (o.shards > 1) row.shard = std::to_string(o.shard) + "/" + std::to_string(o.shards);
  const std::int64_t run_id = store.begin_run(row);
  const auto end_run = [&](int status) {
    try {
      store.end_run(run_id, status);
    } catch (const std::exception&) {  // a full disk: the row keeps ended = NULL, the run's own error stands
    }
  };
  try {
    EnsembleOutcome out = run_plan(o, spec, cases, db_path, store);
    out.exit_status = out.interrupted > 0 || (o.interrupt && o.interrupt->load()) ? kExitInterrupted
                      : out.failed > 0                                            ? kExitFailure
                                                                                  : kExitOk;
    end_run(out.exit_status);
    return out;
  } catch (...) {
    end_run(exit_code_of_current_exception());
    throw;
  }
}

namespace {

EnsembleOutcome run_plan(const EnsembleOptions& o, const StudySpec& spec, const std::vector<StudyCase>& cases,
                         const std::string& db_path, ResultStore& store) {
  CheckpointSettings checkpoints;
  checkpoints.directory = checkpoint_directory(db_path);
  checkpoints.every_seconds = o.checkpoint_every;
  checkpoints.interrupt = o.interrupt;
  checkpoints.study = to_json(spec).dump();
  if (o.start_new) {
    const int removed = remove_checkpoints(checkpoints.directory);
    if (removed > 0 && !o.quiet) std::fprintf(stderr, "sdem run: --new: %d checkpoint(s) removed\n", removed);
  }
  const auto finished = store.finished();

  EnsembleOutcome out;
  // Without a stopping rule the plan is fixed: every (case, replicate) of this shard. With one,
  // each case runs replicates 0, 1, 2, ... until the writer, which sees them in order, finds its
  // target met (or max_realisations reached); the input then stops feeding it, and results that
  // arrive after the stop are discarded, so the stored set never depends on the thread count.
  std::vector<Job> plan;
  const int per_case = spec.stopping ? spec.stopping->max_realisations : spec.realisations;
  std::vector<int> next_replicate(cases.size(), 0);
  std::deque<std::atomic<bool>> stopped(cases.size());
  for (const StudyCase& c : cases) {
    if (spec.stopping) {
      int stored = 0;
      for (const auto& [ci, r] : finished)
        if (ci == c.index) stored = std::max(stored, r + 1);
      next_replicate[c.index] = stored;
      out.skipped += stored;
      const StoppingState st = evaluate_stopping(store.database(), *spec.stopping, spec.realisations, c.index);
      stopped[c.index] = st.stopped();
      continue;
    }
    for (int r = 0; r < spec.realisations; ++r) {
      if ((static_cast<long long>(c.index) * spec.realisations + r) % o.shards != o.shard) continue;
      ++out.planned;
      if (finished.count({c.index, r})) {
        ++out.skipped;
        continue;
      }
      plan.push_back({c.index, r});
    }
  }
  std::size_t cursor = 0;  // round robin over the cases of a stopping study
  auto next_job = [&](Job& job) {
    if (!spec.stopping) {
      if (cursor >= plan.size()) return false;
      job = plan[cursor++];
      return true;
    }
    for (std::size_t k = 0; k < cases.size(); ++k) {
      const std::size_t c = (cursor + k) % cases.size();
      if (stopped[c] || next_replicate[c] >= per_case) continue;
      job = {static_cast<int>(c), next_replicate[c]++};
      cursor = c + 1;
      ++out.planned;
      return true;
    }
    return false;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const bool live = !o.quiet && isatty(STDERR_FILENO);
  auto progress = [&](bool final) {
    if (o.quiet) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int processed = out.done + out.failed;
    if (spec.stopping) {
      std::fprintf(stderr, "%s%d realisations, %d failed, %d already done, elapsed %.0f s%s", live ? "\r" : "",
                   processed, out.failed, out.skipped, elapsed, live && !final ? "" : "\n");
    } else {
      const double eta = processed > 0 ? elapsed / processed * (static_cast<double>(plan.size()) - processed) : 0.0;
      std::fprintf(stderr, "%s%d/%zu realisations, %d failed, %d already done, elapsed %.0f s, ETA %.0f s%s",
                   live ? "\r" : "", processed, plan.size(), out.failed, out.skipped, elapsed, eta,
                   live && !final ? "" : "\n");
    }
    std::fflush(stderr);
  };
  if (!o.quiet) {
    if (spec.stopping)
      std::fprintf(stderr, "sdem run: %s -> %s: %zu case(s) x %d to %d realisation(s), stopping on %s (%s band)\n",
                   o.study.c_str(), db_path.c_str(), cases.size(), spec.realisations, spec.stopping->max_realisations,
                   spec.stopping->quantity.c_str(), spec.stopping->kind.c_str());
    else
      std::fprintf(stderr, "sdem run: %s -> %s: %zu case(s) x %d realisation(s), %zu to run\n", o.study.c_str(),
                   db_path.c_str(), cases.size(), spec.realisations, plan.size());
  }

  // The writer's work for one finished realisation (serial, in plan order).
  auto write_outcome = [&](const Outcome& outcome) {
    const Outcome* oc = &outcome;
    if (oc->interrupted) {
      ++out.interrupted;  // its checkpoint stays for the next run
      return;
    }
    if (spec.stopping && stopped[oc->job.case_index]) {
      ++out.discarded;  // started before its case stopped: not part of the study
      remove_checkpoint(checkpoints, {oc->job.case_index, oc->job.replicate, spec.seed});
      return;
    }
    const auto w0 = std::chrono::steady_clock::now();
    store.write(oc->job.case_index, oc->job.replicate, spec.seed, oc->result.get(), oc->error, oc->seconds);
    remove_checkpoint(checkpoints, {oc->job.case_index, oc->job.replicate, spec.seed});
    out.write_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    if (oc->result) {
      ++out.done;
      out.resumed += oc->result->resumed_stage >= 0;
    } else {
      ++out.failed;
      if (!o.quiet)
        std::fprintf(stderr, "%scase %d replicate %d failed: %s\n", live ? "\n" : "", oc->job.case_index,
                     oc->job.replicate, oc->error.c_str());
    }
    if (spec.stopping) {
      const StoppingState st =
          evaluate_stopping(store.database(), *spec.stopping, spec.realisations, oc->job.case_index);
      stopped[oc->job.case_index] = st.stopped();
      if (!o.quiet) std::fprintf(stderr, "%scase %d: %s\n", live ? "\r" : "", oc->job.case_index, describe(st).c_str());
    }
    progress(false);
  };
  std::atomic<bool> write_failed{false};
  std::exception_ptr write_error;
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  const int tokens = std::max(1, arena.max_concurrency());
  arena.execute([&] {
    tbb::parallel_pipeline(
        static_cast<std::size_t>(tokens),
        tbb::make_filter<void, Job>(tbb::filter_mode::serial_in_order,
                                    [&](tbb::flow_control& fc) {
                                      Job job{0, 0};
                                      if (write_failed || (o.interrupt && o.interrupt->load()) || !next_job(job))
                                        fc.stop();
                                      return job;
                                    }) &
            tbb::make_filter<Job, std::shared_ptr<Outcome>>(
                tbb::filter_mode::parallel,
                [&](Job job) {
                  auto oc = std::make_shared<Outcome>();
                  oc->job = job;
                  const auto s0 = std::chrono::steady_clock::now();
                  try {
                    oc->result = std::make_unique<RealisationResult>(run_realisation(
                        cases[job.case_index].spec, spec.seed, job.case_index, job.replicate, {}, &checkpoints));
                  } catch (const Interrupted& e) {
                    oc->interrupted = true;
                  } catch (const std::exception& e) {
                    oc->error = e.what();
                  }
                  oc->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
                  return oc;
                }) &
            tbb::make_filter<std::shared_ptr<Outcome>, void>(tbb::filter_mode::serial_in_order,
                                                             [&](std::shared_ptr<Outcome> oc) {
                                                               // The writer never throws into the pipeline (a cancelled
                                                               // pipeline drops the tokens in flight): the first error
                                                               // stops the input, and is rethrown below.
                                                               if (write_failed) return;
                                                               try {
                                                                 write_outcome(*oc);
                                                               } catch (...) {
                                                                 write_error = std::current_exception();
                                                                 write_failed = true;
                                                               }
                                                             }));
  });
  if (write_error) std::rethrow_exception(write_error);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (live || out.done + out.failed + out.discarded == 0) progress(true);
  return out;
}

}  // namespace

}  // namespace sdem
