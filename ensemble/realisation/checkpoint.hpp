#pragma once
/// Checkpoints of running realisations (docs/RELIABILITY.md, "Checkpoints"): one file per
/// realisation in `<database>.checkpoints/`, written atomically (a temporary file, fsync, rename),
/// with a header (format version, physics identity, build, study, case, replicate, seed) and a
/// checksum over everything. A checkpoint that fails any check is ignored with a warning, and the
/// realisation starts again from its beginning.
#include "engine/core/archive.hpp"

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

namespace sdem {

struct CheckpointSettings {
  std::string directory;                         ///< where the files go (created on the first write)
  double every_seconds = 0.0;                    ///< wall-clock time between saves; 0: only when interrupted [s]
  const std::atomic<bool>* interrupt = nullptr;  ///< set by SIGTERM/SIGINT: save now and stop
  std::string study;                             ///< the stamp: run_realisation sets its case's identity
                                                 ///< (study/growth.hpp, case_identity)
};

/// What identifies one realisation's checkpoint.
struct CheckpointKey {
  int case_index = 0;
  int replicate = 0;
  std::uint64_t seed = 0;
};

/// The file of this realisation's checkpoint.
std::string checkpoint_path(const CheckpointSettings& s, const CheckpointKey& k);
/// Writes the payload atomically (the previous checkpoint stays valid until the rename).
void write_checkpoint(const CheckpointSettings& s, const CheckpointKey& k, const std::string& payload);
/// The payload of a valid checkpoint, or nothing (with a warning on stderr when a file was there
/// but did not pass: damaged, another build, physics identity or study).
std::optional<std::string> read_checkpoint(const CheckpointSettings& s, const CheckpointKey& k);
/// Removes this realisation's checkpoint (it has committed).
void remove_checkpoint(const CheckpointSettings& s, const CheckpointKey& k);
/// Removes every checkpoint of the database (sdem run --new). Returns how many.
int remove_checkpoints(const std::string& directory);
/// The checkpoint directory of a database.
std::string checkpoint_directory(const std::string& database);

}  // namespace sdem
