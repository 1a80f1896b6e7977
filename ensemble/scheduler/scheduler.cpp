#include "ensemble/scheduler/scheduler.hpp"

#include "engine/core/error.hpp"
#include "ensemble/analysis/analysis.hpp"
#include "ensemble/io/provenance.hpp"
#include "ensemble/realisation/checkpoint.hpp"
#include "ensemble/realisation/realisation.hpp"
#include "ensemble/store/store.hpp"
#include "ensemble/study/growth.hpp"
#include "ensemble/study/reader.hpp"

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <deque>
#include <exception>
#include <iterator>
#include <mutex>
#include <set>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <memory>

namespace sdem {
namespace {

struct Job {  // trivial: TBB passes small trivial tokens by value
  int case_index;
  int replicate;
  long ordinal;  // its place in the plan (0, 1, ...)
};

// The threads of the run's realisations: each runs on `base` (the study's simulation/threads,
// capped at the CPUs); once the plan has nothing left to start, the threads no realisation
// holds are lent to the ones still running (each asks at its resumable points and sets its
// simulation's thread count; the results do not depend on it). Running realisation k (in plan
// order) of n then may use total / n of the run's `total` threads, one more for the first
// total % n, and never fewer than `base`.
class ThreadLender {
 public:
  ThreadLender(int total, int base) : total_(total), base_(base) {}

  /// The plan handed out a realisation (it starts when a thread is free).
  void issue() {
    std::lock_guard<std::mutex> lock(m_);
    ++waiting_;
  }
  void start(long ordinal) {
    std::lock_guard<std::mutex> lock(m_);
    running_.insert(ordinal);
    --waiting_;
  }
  void finish(long ordinal) {
    std::lock_guard<std::mutex> lock(m_);
    running_.erase(ordinal);
  }
  /// Nothing more will start.
  void close() {
    std::lock_guard<std::mutex> lock(m_);
    closed_ = true;
  }
  /// The threads realisation `ordinal` may use now: `base` until nothing is left to start, then
  /// a share of the run's.
  int allowance(long ordinal) {
    std::lock_guard<std::mutex> lock(m_);
    if (!closed_ || waiting_ > 0 || running_.empty()) return base_;
    const int n = static_cast<int>(running_.size());
    const int k = static_cast<int>(std::distance(running_.begin(), running_.find(ordinal)));
    const int share = std::max(base_, total_ / n + (k < total_ % n ? 1 : 0));
    widest_ = std::max(widest_, share);
    return share;
  }
  /// The most threads lent to one realisation (0: none lent).
  int widest() {
    std::lock_guard<std::mutex> lock(m_);
    return widest_ > base_ ? widest_ : 0;
  }

 private:
  std::mutex m_;
  int total_, base_;
  std::set<long> running_;
  int waiting_ = 0;  // handed out, not started
  bool closed_ = false;
  int widest_ = 0;
};

struct Outcome {
  Job job;
  std::unique_ptr<RealisationResult> result;  // null when failed or interrupted
  std::string error;
  bool interrupted = false;
  double seconds = 0.0;
};

struct RunThreads {
  int at_once = 1;  // realisations run at once
  int inner = 1;    // threads of each one's simulation (until the tail lends it more)
};
RunThreads run_threads(const EnsembleOptions& o, const StudySpec& spec);

EnsembleOutcome run_plan(const EnsembleOptions& o, const StudySpec& spec, const std::vector<StudyCase>& cases,
                         const std::string& db_path, ResultStore& store, const RunThreads& threads);

// A shard's database holds only that shard's realisations. One started by an sdem that assigned
// them otherwise (before shard_of) would, resumed, run another shard's share and leave the merge
// two copies: refused before anything is written.
void refuse_foreign_realisations(ResultStore& store, const EnsembleOptions& o, const std::string& db_path) {
  for (const auto& [c, r] : store.finished())
    if (shard_of(c, r, o.shards) != o.shard)
      throw InputError(db_path + ": holds case " + std::to_string(c) + " replicate " + std::to_string(r) +
                       ", which belongs to shard " + std::to_string(shard_of(c, r, o.shards)) + " of " +
                       std::to_string(o.shards) + ", not " + std::to_string(o.shard) +
                       " (a shard database of an earlier sdem, which assigned the realisations by (case x "
                       "realisations + replicate) mod N, or another shard's): finish it with the sdem that "
                       "started it, or give another --db");
}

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
  if (o.shards > 1) refuse_foreign_realisations(store, o, db_path);
  // The run's row in `runs` (provenance): its end and exit status are written however it ends,
  // short of a kill (then they stay NULL).
  RunStart row;
  row.command = o.command.empty() ? "sdem run " + o.study : o.command;
  const RunThreads threads = run_threads(o, spec);
  row.threads = threads.at_once;
  if (o.shards > 1) row.shard = std::to_string(o.shard) + "/" + std::to_string(o.shards);
  const std::int64_t run_id = store.begin_run(row);
  const auto end_run = [&](int status) {
    try {
      store.end_run(run_id, status);
    } catch (const std::exception&) {  // a full disk: the row keeps ended = NULL, the run's own error stands
    }
  };
  try {
    EnsembleOutcome out = run_plan(o, spec, cases, db_path, store, threads);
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

// The realisations to run, in the order the pipeline's input takes them. Without a stopping rule
// the plan is fixed: every (case, replicate) of this shard not in the database. With one, each
// case runs replicates 0, 1, 2, ... until the writer, which sees them in order, finds its target
// met (or max_realisations reached); the input then stops feeding it, and results that arrive
// after the stop are discarded, so the stored set never depends on the thread count.
class Plan {
 public:
  Plan(const EnsembleOptions& o, const StudySpec& spec, const std::vector<StudyCase>& cases, ResultStore& store,
       EnsembleOutcome& out)
      : spec_(spec), cases_(cases), next_replicate_(cases.size(), 0), stopped_(cases.size()) {
    const auto finished = store.finished();
    for (const StudyCase& c : cases) {
      if (spec.stopping) {
        int stored = 0;
        for (const auto& [ci, r] : finished)
          if (ci == c.index) stored = std::max(stored, r + 1);
        next_replicate_[c.index] = stored;
        out.skipped += stored;
        stopped_[c.index] = evaluate_stopping(store.database(), *spec.stopping, spec.realisations, c.index).stopped();
        continue;
      }
      for (int r = 0; r < spec.realisations; ++r) {
        if (shard_of(c.index, r, o.shards) != o.shard) continue;
        ++out.planned;
        if (finished.count({c.index, r})) {
          ++out.skipped;
          continue;
        }
        fixed_.push_back({c.index, r, 0});
      }
    }
  }

  /// The next realisation to run (serial: the pipeline's input); false when there is none.
  bool next(Job& job, EnsembleOutcome& out) {
    if (!spec_.stopping) {
      if (cursor_ >= fixed_.size()) return false;
      job = fixed_[cursor_++];
      return true;
    }
    const int per_case = spec_.stopping->max_realisations;
    for (std::size_t k = 0; k < cases_.size(); ++k) {  // round robin over the cases still running
      const std::size_t c = (cursor_ + k) % cases_.size();
      if (stopped_[c] || next_replicate_[c] >= per_case) continue;
      job = {static_cast<int>(c), next_replicate_[c]++, 0};
      cursor_ = c + 1;
      ++out.planned;
      return true;
    }
    return false;
  }

  bool stopped(int case_index) const { return stopped_[case_index]; }
  void set_stopped(int case_index, bool stopped) { stopped_[case_index] = stopped; }
  /// The realisations of a fixed plan (0 with a stopping rule).
  std::size_t fixed_size() const noexcept { return fixed_.size(); }

 private:
  const StudySpec& spec_;
  const std::vector<StudyCase>& cases_;
  std::vector<Job> fixed_;
  std::vector<int> next_replicate_;
  std::deque<std::atomic<bool>> stopped_;  // read by the input, written by the writer
  std::size_t cursor_ = 0;
};

// What a run prints on stderr: the plan, then progress as realisations are written.
class Progress {
 public:
  Progress(const EnsembleOptions& o, const StudySpec& spec, const EnsembleOutcome& out, std::size_t fixed)
      : o_(o), spec_(spec), out_(out), fixed_(fixed), live_(!o.quiet && isatty(STDERR_FILENO)) {}

  bool live() const noexcept { return live_; }
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

  void announce(const std::string& db_path, std::size_t cases) const {
    if (o_.quiet) return;
    if (spec_.stopping)
      std::fprintf(stderr, "sdem run: %s -> %s: %zu case(s) x %d to %d realisation(s), stopping on %s (%s band)\n",
                   o_.study.c_str(), db_path.c_str(), cases, spec_.realisations, spec_.stopping->max_realisations,
                   spec_.stopping->quantity.c_str(), spec_.stopping->kind.c_str());
    else
      std::fprintf(stderr, "sdem run: %s -> %s: %zu case(s) x %d realisation(s), %zu to run\n", o_.study.c_str(),
                   db_path.c_str(), cases, spec_.realisations, fixed_);
  }

  void report(bool final) const {
    if (o_.quiet) return;
    const int processed = out_.done + out_.failed;
    if (spec_.stopping) {
      std::fprintf(stderr, "%s%d realisations, %d failed, %d already done, elapsed %.0f s%s", live_ ? "\r" : "",
                   processed, out_.failed, out_.skipped, elapsed(), live_ && !final ? "" : "\n");
    } else {
      const double eta = processed > 0 ? elapsed() / processed * (static_cast<double>(fixed_) - processed) : 0.0;
      std::fprintf(stderr, "%s%d/%zu realisations, %d failed, %d already done, elapsed %.0f s, ETA %.0f s%s",
                   live_ ? "\r" : "", processed, fixed_, out_.failed, out_.skipped, elapsed(), eta,
                   live_ && !final ? "" : "\n");
    }
    std::fflush(stderr);
  }

 private:
  const EnsembleOptions& o_;
  const StudySpec& spec_;
  const EnsembleOutcome& out_;
  std::size_t fixed_;
  bool live_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

// The writer's work for one finished realisation (serial, in plan order): store it, or count it
// as interrupted or discarded; with a stopping rule, decide whether its case stops.
struct Writer {
  const EnsembleOptions& o;
  const StudySpec& spec;
  const CheckpointSettings& checkpoints;
  ResultStore& store;
  Plan& plan;
  const Progress& progress;
  EnsembleOutcome& out;

  void operator()(const Outcome& oc) {
    if (oc.interrupted) {
      ++out.interrupted;  // its checkpoint stays for the next run
      return;
    }
    const CheckpointKey key{oc.job.case_index, oc.job.replicate, spec.seed};
    if (spec.stopping && plan.stopped(oc.job.case_index)) {
      ++out.discarded;  // started before its case stopped: not part of the study
      remove_checkpoint(checkpoints, key);
      return;
    }
    const auto w0 = std::chrono::steady_clock::now();
    store.write(oc.job.case_index, oc.job.replicate, spec.seed, oc.result.get(), oc.error, oc.seconds);
    remove_checkpoint(checkpoints, key);
    out.write_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    if (oc.result) {
      ++out.done;
      out.resumed += oc.result->resumed_stage >= 0;
    } else {
      ++out.failed;
      if (!o.quiet)
        std::fprintf(stderr, "%scase %d replicate %d failed: %s\n", progress.live() ? "\n" : "", oc.job.case_index,
                     oc.job.replicate, oc.error.c_str());
    }
    if (spec.stopping) {
      const StoppingState st =
          evaluate_stopping(store.database(), *spec.stopping, spec.realisations, oc.job.case_index);
      plan.set_stopped(oc.job.case_index, st.stopped());
      if (!o.quiet)
        std::fprintf(stderr, "%scase %d: %s\n", progress.live() ? "\r" : "", oc.job.case_index, describe(st).c_str());
    }
    progress.report(false);
  }
};

// One realisation on a worker thread: its result, its failure, or its interruption.
std::shared_ptr<Outcome> run_job(const Job& job, const StudySpec& spec, const std::vector<StudyCase>& cases,
                                 const CheckpointSettings& checkpoints, ThreadLender& lender) {
  auto oc = std::make_shared<Outcome>();
  oc->job = job;
  const auto s0 = std::chrono::steady_clock::now();
  lender.start(job.ordinal);
  struct Finish {
    ThreadLender& lender;
    long ordinal;
    ~Finish() { lender.finish(ordinal); }
  } finish{lender, job.ordinal};
  try {
    oc->result = std::make_unique<RealisationResult>(
        run_realisation(cases[job.case_index].spec, spec.seed, job.case_index, job.replicate, {}, &checkpoints,
                        [&lender, ordinal = job.ordinal] { return lender.allowance(ordinal); }));
  } catch (const Interrupted&) {
    oc->interrupted = true;
  } catch (const std::exception& e) {
    oc->error = e.what();
  }
  oc->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
  return oc;
}

// Threads: realisations at once x each one's simulation/threads within the CPUs this process
// may use, capped with a warning (the stored study stays as it is: the same file is the same
// study on a node with fewer cores; the results do not depend on the threads).
RunThreads run_threads(const EnsembleOptions& o, const StudySpec& spec) {
  const int cores = usable_cores();
  RunThreads t;
  t.inner = spec.threads > 0 ? spec.threads : cores;
  if (t.inner > cores) {
    if (!o.quiet)
      std::fprintf(stderr,
                   "sdem run: warning: simulation/threads %d is more than the %d CPU(s) this process may use (its "
                   "affinity mask); each realisation runs on %d (the study is unchanged)\n",
                   t.inner, cores, cores);
    t.inner = cores;
  }
  t.at_once = o.threads > 0 ? std::min(o.threads, cores) : cores;
  if (t.at_once * t.inner > cores) {
    const int fit = std::max(1, cores / t.inner);
    if (!o.quiet)
      std::fprintf(stderr,
                   "sdem run: warning: %d realisation(s) at once x simulation/threads %d is more than the %d "
                   "CPU(s) this process may use; running %d at once\n",
                   t.at_once, t.inner, cores, fit);
    t.at_once = fit;
  }
  return t;
}

EnsembleOutcome run_plan(const EnsembleOptions& o, const StudySpec& spec, const std::vector<StudyCase>& cases,
                         const std::string& db_path, ResultStore& store, const RunThreads& threads) {
  CheckpointSettings checkpoints;
  checkpoints.directory = checkpoint_directory(db_path);
  checkpoints.every_seconds = o.checkpoint_every;
  checkpoints.interrupt = o.interrupt;
  // checkpoints.study: each realisation stamps its own with its case's identity (run_realisation).
  if (o.start_new) {
    const int removed = remove_checkpoints(checkpoints.directory);
    if (removed > 0 && !o.quiet) std::fprintf(stderr, "sdem run: --new: %d checkpoint(s) removed\n", removed);
  }
  EnsembleOutcome out;
  Plan plan(o, spec, cases, store, out);
  const Progress progress(o, spec, out, plan.fixed_size());
  if (!store.growth().empty() && !o.quiet)
    std::fprintf(stderr, "sdem run: %s: the study grew (%s); the stored study is updated, only what it adds runs\n",
                 db_path.c_str(), store.growth().c_str());
  progress.announce(db_path, cases.size());
  Writer write{o, spec, checkpoints, store, plan, progress, out};
  // plan (serial) -> realisations (parallel) -> writer (serial, in order). The writer never
  // throws into the pipeline (a cancelled pipeline drops the tokens in flight): the first error
  // stops the input, and is rethrown below.
  std::atomic<bool> write_failed{false};
  std::exception_ptr write_error;
  tbb::task_arena arena(threads.at_once);
  ThreadLender lender(threads.at_once * threads.inner, threads.inner);
  // Tokens: a finished realisation holds its token until the writer, which takes them in plan
  // order, has stored it; twice the threads let the next ones start meanwhile (the arena still
  // runs at most `threads` at once). With a stopping rule one per thread: realisations started
  // ahead of a stop are discarded.
  const int tokens = spec.stopping ? threads.at_once : 2 * threads.at_once;
  long ordinal = 0;
  arena.execute([&] {
    tbb::parallel_pipeline(
        static_cast<std::size_t>(tokens),
        tbb::make_filter<void, Job>(tbb::filter_mode::serial_in_order,
                                    [&](tbb::flow_control& fc) {
                                      Job job{0, 0, 0};
                                      if (write_failed || (o.interrupt && o.interrupt->load()) ||
                                          !plan.next(job, out)) {
                                        lender.close();
                                        fc.stop();
                                      } else {
                                        job.ordinal = ordinal++;
                                        lender.issue();
                                      }
                                      return job;
                                    }) &
            tbb::make_filter<Job, std::shared_ptr<Outcome>>(
                tbb::filter_mode::parallel, [&](Job job) { return run_job(job, spec, cases, checkpoints, lender); }) &
            tbb::make_filter<std::shared_ptr<Outcome>, void>(tbb::filter_mode::serial_in_order,
                                                             [&](std::shared_ptr<Outcome> oc) {
                                                               if (write_failed) return;
                                                               try {
                                                                 write(*oc);
                                                               } catch (...) {
                                                                 write_error = std::current_exception();
                                                                 write_failed = true;
                                                               }
                                                             }));
  });
  if (write_error) std::rethrow_exception(write_error);
  out.widest = lender.widest();
  out.seconds = progress.elapsed();
  if (progress.live() || out.done + out.failed + out.discarded == 0) progress.report(true);
  return out;
}

}  // namespace

}  // namespace sdem
