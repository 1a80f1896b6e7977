#pragma once
/// One realisation of one case: its records are a function of the case's spec, the study seed,
/// the case index and the replicate index alone (its one side effect: the VTK snapshots the spec
/// asks for, written to spec.vtk_directory). Random streams are keyed by (seed, case, replicate, stream);
/// in a paired study (the default) the case index is left out of the key, so replicate r draws
/// the same sizes, positions and roughness factors in every case.
#include "engine/loading/laboratory.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/realisation/checkpoint.hpp"
#include "ensemble/study/study.hpp"

#include <functional>
#include <vector>

namespace sdem {

/// Its records, stage summaries and peak overlap (LabOutcome: what the scalars are read from),
/// and what the run cost.
struct RealisationResult : LabOutcome {
  double seconds = 0.0;    ///< wall-clock time, over every session of a resumed realisation [s]
  int resumed_stage = -1;  ///< the stage a checkpoint was resumed in (-1: not resumed)
  /// Wall-clock time of each stage, parallel to `stages` (a resumed stage: over every session;
  /// the specimen's generation counts to the first stage) [s].
  std::vector<double> stage_seconds;
};

/// With `checkpoints`, a valid checkpoint of this realisation is resumed (its records are
/// identical to an uninterrupted run's, bit for bit), checkpoints are saved as the settings say,
/// and a set interrupt flag saves one and throws Interrupted. The caller removes the checkpoint
/// once the result is committed.
///
/// `threads`, when given, is asked at the laboratory's resumable points how many threads the
/// simulation may use from there (0: keep them); the results do not depend on it.
using ThreadAllowance = std::function<int()>;
RealisationResult run_realisation(const StudySpec& spec, std::uint64_t seed, int case_index, int replicate,
                                  const RecordSink& on_record = {}, const CheckpointSettings* checkpoints = nullptr,
                                  const ThreadAllowance& threads = {});

}  // namespace sdem
