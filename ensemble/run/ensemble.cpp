#include "ensemble/run/ensemble.hpp"

#include "engine/core/error.hpp"
#include "ensemble/run/realisation.hpp"
#include "ensemble/store/store.hpp"
#include "ensemble/study/reader.hpp"

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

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
  std::unique_ptr<RealisationResult> result;  // null when failed
  std::string error;
  double seconds = 0.0;
};

}  // namespace

EnsembleOutcome run_ensemble(const EnsembleOptions& o) {
  if (o.shards < 1 || o.shard < 0 || o.shard >= o.shards)
    throw InputError("--shard: must be K/N with 0 <= K < N (got " + std::to_string(o.shard) + "/" + std::to_string(o.shards) + ")");
  if (o.threads < 0) throw InputError("--threads: must be >= 0 (0 = all cores)");
  const StudySpec spec = read_study_file(o.study);
  const std::vector<StudyCase> cases = expand_cases(spec);
  std::string db_path = o.database.empty() ? spec.database : o.database;
  if (o.shards > 1 && o.database.empty()) db_path += ".shard" + std::to_string(o.shard) + "of" + std::to_string(o.shards);
  ResultStore store(db_path, spec, cases, o.start_new);
  const auto finished = store.finished();

  std::vector<Job> plan;
  EnsembleOutcome out;
  for (const StudyCase& c : cases) {
    for (int r = 0; r < spec.realisations; ++r) {
      if ((c.index * spec.realisations + r) % o.shards != o.shard) continue;
      ++out.planned;
      if (finished.count({c.index, r})) {
        ++out.skipped;
        continue;
      }
      plan.push_back({c.index, r});
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const bool live = !o.quiet && isatty(STDERR_FILENO);
  auto progress = [&](bool final) {
    if (o.quiet) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int processed = out.done + out.failed;
    const double eta = processed > 0 ? elapsed / processed * (static_cast<double>(plan.size()) - processed) : 0.0;
    std::fprintf(stderr, "%s%d/%zu realisations, %d failed, %d already done, elapsed %.0f s, ETA %.0f s%s",
                 live ? "\r" : "", processed, plan.size(), out.failed, out.skipped, elapsed, eta,
                 live && !final ? "" : "\n");
    std::fflush(stderr);
  };
  if (!o.quiet)
    std::fprintf(stderr, "sdem run: %s -> %s: %zu case(s) x %d realisation(s), %zu to run\n", o.study.c_str(),
                 db_path.c_str(), cases.size(), spec.realisations, plan.size());

  std::size_t next = 0;
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  const int tokens = std::max(1, arena.max_concurrency());
  arena.execute([&] {
    tbb::parallel_pipeline(
        static_cast<std::size_t>(tokens),
        tbb::make_filter<void, Job>(tbb::filter_mode::serial_in_order,
                                    [&](tbb::flow_control& fc) {
                                      if (next >= plan.size()) {
                                        fc.stop();
                                        return Job{0, 0};
                                      }
                                      return plan[next++];
                                    }) &
            tbb::make_filter<Job, std::shared_ptr<Outcome>>(
                tbb::filter_mode::parallel,
                [&](Job job) {
                  auto oc = std::make_shared<Outcome>();
                  oc->job = job;
                  const auto s0 = std::chrono::steady_clock::now();
                  try {
                    oc->result = std::make_unique<RealisationResult>(
                        run_realisation(cases[job.case_index].spec, spec.seed, job.case_index, job.replicate));
                  } catch (const std::exception& e) {
                    oc->error = e.what();
                  }
                  oc->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
                  return oc;
                }) &
            tbb::make_filter<std::shared_ptr<Outcome>, void>(
                tbb::filter_mode::serial_in_order, [&](std::shared_ptr<Outcome> oc) {
                  const auto w0 = std::chrono::steady_clock::now();
                  store.write(oc->job.case_index, oc->job.replicate, spec.seed, oc->result.get(), oc->error, oc->seconds);
                  out.write_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
                  if (oc->result) ++out.done;
                  else {
                    ++out.failed;
                    if (!o.quiet)
                      std::fprintf(stderr, "%scase %d replicate %d failed: %s\n", live ? "\n" : "",
                                   oc->job.case_index, oc->job.replicate, oc->error.c_str());
                  }
                  progress(false);
                }));
  });
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (live || plan.empty()) progress(true);
  return out;
}

}  // namespace sdem
