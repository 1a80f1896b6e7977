#pragma once
/// How a study file relates to the study a database already holds (docs/STUDY.md, "Growing a
/// study"). A study is known by its normalised text; a few changes keep it the same study and
/// only add work or words: a count raised (`realisations`, `stopping/max_realisations`), values
/// added to a sweep's lists (new cases) and `notes` edited. Lowering a count, removing a value, or
/// changing anything else makes it a different study.
#include "ensemble/study/reader.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace sdem {

struct StudyComparison {
  enum class Kind {
    same,       ///< the same normalised text
    grown,      ///< only counts raised and notes edited: the database's results stay valid
    different,  ///< anything else: refused unless the database is replaced
  };
  Kind kind = Kind::same;
  std::string change;   ///< grown: what changed, e.g. "realisations 2 -> 4; notes edited"
  std::string refusal;  ///< different: what changed, with its JSON pointer and the fix
};

/// Compares the stored normalised study with the file's (both normalised, as to_json gives them).
StudyComparison compare_studies(const nlohmann::json& stored, const nlohmann::json& now);

/// The pointer of the first difference between two normalised studies other than their counts
/// and notes ("" when they are one study at two stages of its growth).
std::string difference_beyond_growth(const nlohmann::json& a, const nlohmann::json& b);

/// The pointer of the first value at which two JSON documents differ ("" when they are equal),
/// the keys of an object taken in sorted order.
std::string first_difference(const nlohmann::json& a, const nlohmann::json& b);

/// What identifies a case's realisations across the growth of its study: the case's normalised
/// spec without the counts, the notes and the sweep (whose value for this case is already in the
/// spec). A checkpoint is stamped with it, so growing a study leaves the checkpoints of its
/// running realisations valid.
std::string case_identity(const nlohmann::json& case_spec);

/// A case is known by its parameters, and keeps its index for life: the cases of a grown study
/// take the indices the database gave them (`stored`: its cases table, index and parameters), a
/// new case the next free index, in the sweep's order; the cases are then sorted by index (so
/// cases[k].index == k). InputError when a stored case is not among them.
void keep_case_indices(std::vector<StudyCase>& cases, const std::vector<std::pair<int, nlohmann::json>>& stored);

/// The shard (0 to shards - 1) that runs replicate r of case c: (c + r) mod shards. It depends on
/// neither the number of realisations nor of cases, so growing a study never moves a realisation
/// to another shard; each case's replicates go round the shards, starting at shard c mod N.
/// (sdem until 2026-12 used (c x realisations + r) mod N.)
int shard_of(int case_index, int replicate, int shards);

}  // namespace sdem
