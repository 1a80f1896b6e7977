#pragma once
/// Incomplete studies said plainly: per case, what the study asks of it in this database (its
/// realisations, a shard's share of them, a stopping rule's range), what is done, failed and not
/// yet run, and which replicates are absent (with the shard they belong to); for the database
/// as a whole, whether it is one shard's own database, or a merge that lacks a shard. Read from
/// the stored study and the `runs` table (docs/RELIABILITY.md, "Incomplete studies").
#include "ensemble/stats/stopping.hpp"
#include "ensemble/store/queries.hpp"
#include "ensemble/store/runs.hpp"

#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace sdem {

/// What the database holds of its study.
struct DatabaseScope {
  int shard = -1;                   ///< K of a shard's own database (its runs were `--shard K/N`)
  int shards = 0;                   ///< N of the study's shards, where the runs table knows it
  bool merged = false;              ///< written by `sdem merge`
  std::vector<int> missing_shards;  ///< a merge: shards none of whose runs was merged in
};

/// Fills each case's asked, asked_max, stopping, stopped, absent and absent_shard, and `scope`:
/// `realisations` and `max_realisations` (a stopping rule's) of the stored study, the
/// (case, replicate) pairs stored, the runs rows and the stopping states.
void fill_completeness(std::map<int, CaseInfo>& cases, int realisations, std::optional<int> max_realisations,
                       const std::set<std::pair<int, int>>& stored, const std::vector<RunRecord>& runs,
                       const std::map<int, StoppingState>& stopping, DatabaseScope& scope);

/// "2 done, 0 failed, 1 not yet run of 3" (a stopping rule: "of 3 to 20, stopped").
std::string describe_counts(const CaseInfo& info);
/// "replicates 2, 5 (shard 1/3), ..." of the absent ones (at most `limit` listed).
std::string describe_absent(const CaseInfo& info, int shards, std::size_t limit = 10);
/// The warnings (without a prefix): a shard's own database, a merge missing a shard, and each
/// case not complete.
std::vector<std::string> completeness_warnings(const std::map<int, CaseInfo>& cases, const DatabaseScope& scope);

}  // namespace sdem
