#include "ensemble/stats/completeness.hpp"

#include "ensemble/io/text.hpp"
#include "ensemble/study/growth.hpp"

#include <algorithm>
#include <cstdio>

namespace sdem {
namespace {

// "K/N" of a runs row: (K, N), or (-1, 0) when it is not one.
std::pair<int, int> parse_shard_text(const std::string& text) {
  int k = -1, n = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &k, &n, &tail) != 2 || k < 0 || n < 1 || k >= n) return {-1, 0};
  return {k, n};
}

}  // namespace

void fill_completeness(std::map<int, CaseInfo>& cases, int realisations, std::optional<int> max_realisations,
                       const std::set<std::pair<int, int>>& stored, const std::vector<RunRecord>& runs,
                       const std::map<int, StoppingState>& stopping, DatabaseScope& scope) {
  scope = DatabaseScope{};
  // The database's own rows (source empty): a merge, or runs of one shard; the rows a merge
  // copied (source set) name the shards it took in.
  std::set<int> merged_shards;
  for (const RunRecord& r : runs) {
    const auto [k, n] = parse_shard_text(r.shard);
    if (r.source.empty()) {
      if (r.kind == "merge") scope.merged = true;
      if (r.kind == "run" && k >= 0) {
        scope.shard = k;
        scope.shards = n;
      }
    } else if (k >= 0) {
      merged_shards.insert(k);
      scope.shards = n;
    }
  }
  if (scope.merged) {
    scope.shard = -1;  // a merge holds (or should hold) every shard
    for (int k = 0; k < scope.shards; ++k)
      if (!merged_shards.count(k)) scope.missing_shards.push_back(k);
  }
  const int n = scope.shards;
  for (auto& [c, info] : cases) {
    info.stopping = max_realisations.has_value();
    info.absent.clear();
    info.absent_shard.clear();
    if (info.stopping) {
      info.asked = realisations;
      info.asked_max = *max_realisations;
      const auto st = stopping.find(c);
      info.stopped = st != stopping.end() && st->second.stopped();
      continue;
    }
    info.asked = 0;
    for (int r = 0; r < realisations; ++r) {
      const int owner = n > 0 ? shard_of(c, r, n) : -1;
      if (scope.shard >= 0 && owner != scope.shard) continue;  // another shard's
      ++info.asked;
      if (!stored.count({c, r})) {
        info.absent.push_back(r);
        info.absent_shard.push_back(owner);
      }
    }
    info.asked_max = info.asked;
  }
}

std::string describe_counts(const CaseInfo& info) {
  std::string out = std::to_string(info.done) + " done, " + std::to_string(info.failed) + " failed";
  if (info.asked < 0) return out;
  if (info.stopping) {
    out += info.stopped ? std::string(", stopped") : ", " + std::to_string(info.not_run()) + " or more not yet run";
    out += " (asked: " + std::to_string(info.asked) + " to " + std::to_string(info.asked_max) + ")";
    return out;
  }
  out += ", " + std::to_string(info.not_run()) + " not yet run (asked: " + std::to_string(info.asked) + ")";
  return out;
}

std::string describe_absent(const CaseInfo& info, int shards, std::size_t limit) {
  std::string out = info.absent.size() == 1 ? "replicate " : "replicates ";
  for (std::size_t i = 0; i < info.absent.size() && i < limit; ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(info.absent[i]);
    if (info.absent_shard[i] >= 0)
      out += " (shard " + std::to_string(info.absent_shard[i]) + "/" + std::to_string(shards) + ")";
  }
  if (info.absent.size() > limit) out += ", and " + std::to_string(info.absent.size() - limit) + " more";
  return out;
}

std::vector<std::string> completeness_warnings(const std::map<int, CaseInfo>& cases, const DatabaseScope& scope) {
  std::vector<std::string> out;
  if (scope.shard >= 0)
    out.push_back(
        format_text("this database is shard %d/%d of its study (the runs table): it holds "
                    "that shard's share of the realisations; `sdem merge` the %d shards for the study",
                    scope.shard, scope.shards, scope.shards));
  for (int k : scope.missing_shards)
    out.push_back(
        format_text("no run of shard %d/%d was merged into this database: its "
                    "realisations are absent",
                    k, scope.shards));
  for (const auto& [c, info] : cases) {
    if (info.asked < 0 || info.not_run() == 0) continue;
    std::string w = format_text(
        "case %d is incomplete: %d of the %d%s realisation(s) asked for %s "
        "not yet run",
        c, info.not_run(), info.asked, info.stopping ? " or more" : "", info.not_run() == 1 ? "is" : "are");
    if (!info.absent.empty()) w += ": " + describe_absent(info, scope.shards);
    w += format_text("; its intervals are over the %d done", info.done);
    out.push_back(w);
  }
  return out;
}

}  // namespace sdem
