#pragma once
/// `sdem run`: every realisation of every case of a study, in parallel (oneTBB pipeline: plan ->
/// realisations in parallel -> one writer in plan order), into the study's SQLite database.
/// Resumable: finished realisations are kept, interrupted ones redone, nothing duplicated.
#include <atomic>
#include <string>

namespace sdem {

struct EnsembleOptions {
  std::string study;
  std::string database;  ///< empty: the study's `database`
  int threads = 0;       ///< realisations run concurrently; 0 = all cores
  int shard = 0;         ///< this machine's share K of N: realisations with (case x R + replicate) % N == K
  int shards = 1;
  bool quiet = false;
  /// The command line, for the database's `runs` table (empty: "sdem run STUDY").
  std::string command;
  bool start_new = false;
  /// Wall-clock seconds between checkpoints of each running realisation; 0: only when
  /// interrupted (docs/RELIABILITY.md, "Checkpoints") [s].
  double checkpoint_every = 0.0;
  /// Set (by SIGTERM/SIGINT) to stop: running realisations save a checkpoint and stop, nothing
  /// new starts, nothing partial is committed.
  const std::atomic<bool>* interrupt = nullptr;
};

struct EnsembleOutcome {
  int planned = 0;  ///< realisations of this shard (stopping rule: those started)
  int skipped = 0;  ///< already in the database
  int done = 0;
  int failed = 0;
  int discarded = 0;    ///< stopping rule: finished after their case had stopped, not stored
  int interrupted = 0;  ///< stopped by the interrupt, checkpoint written (or none yet): resumable
  int resumed = 0;      ///< continued from a checkpoint
  double seconds = 0.0;
  double write_seconds = 0.0;  ///< time spent writing results
  int widest = 0;              ///< the most threads lent to one of the last realisations (0: none lent)
  /// The run's exit status, decided once: the one written to its `runs` row and the one `sdem run`
  /// returns (kExitInterrupted when a realisation stopped or the interrupt came before the row was
  /// ended; a signal after that changes neither).
  int exit_status = 0;
};

EnsembleOutcome run_ensemble(const EnsembleOptions& options);

}  // namespace sdem
