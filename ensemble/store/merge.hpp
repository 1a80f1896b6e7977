#pragma once
/// `sdem merge OUT IN...`: combines shard databases of one study. Refuses inputs of another study
/// (their stored normalised specs must be identical); a realisation present in several inputs
/// (or already in OUT) is taken once.
#include <string>
#include <vector>

namespace sdem {

struct MergeOutcome {
  int added = 0;       ///< realisations copied into OUT
  int duplicates = 0;  ///< realisations skipped because OUT had them already
};

/// Also copies the inputs' `runs` rows (source = the input's path) and adds a row for this merge
/// (`command`: its command line, empty for "sdem merge OUT").
MergeOutcome merge_databases(const std::string& out, const std::vector<std::string>& inputs,
                             const std::string& command = "");

}  // namespace sdem
