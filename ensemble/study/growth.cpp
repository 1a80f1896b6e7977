#include "ensemble/study/growth.hpp"

#include "engine/core/error.hpp"
#include "ensemble/study/reader.hpp"

#include <algorithm>
#include <set>
#include <unordered_map>

namespace sdem {
namespace {

using nlohmann::json;

// The counts a study may raise without becoming another study, as JSON pointers.
// (With replication, raising /replication/packings raises /realisations with it: replicate r is
// packing r / R, so the new packings take the new replicate indices.)
constexpr const char* kGrowingCounts[] = {"/realisations", "/stopping/max_realisations", "/replication/packings"};

std::string shown(const json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string difference_at(const json& a, const json& b, const std::string& at) {
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (const auto& [k, v] : a.items()) keys.insert(k);
    for (const auto& [k, v] : b.items()) keys.insert(k);
    for (const std::string& k : keys) {
      const std::string here = at + "/" + escape_pointer_token(k);
      if (!a.contains(k) || !b.contains(k)) return here;
      if (std::string d = difference_at(a[k], b[k], here); !d.empty()) return d;
    }
    return "";
  }
  if (a.is_array() && b.is_array()) {
    for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
      if (std::string d = difference_at(a[i], b[i], at + "/" + std::to_string(i)); !d.empty()) return d;
    if (a.size() != b.size()) return at + "/" + std::to_string(std::min(a.size(), b.size()));
    return "";
  }
  return a == b ? "" : (at.empty() ? "/" : at);
}

std::string value_at(const json& doc, const std::string& pointer) {
  const json::json_pointer p(pointer);
  return doc.contains(p) ? shown(doc.at(p)) : "absent";
}

}  // namespace

std::string first_difference(const json& a, const json& b) { return difference_at(a, b, ""); }

namespace {

// The study without what growth may change: counts zeroed, notes and labels removed.
json without_growth(json doc) {
  for (const char* pointer : kGrowingCounts) {
    const json::json_pointer p(pointer);
    if (doc.contains(p)) doc[p] = 0;
  }
  doc.erase("notes");
  doc.erase("labels");
  return doc;
}

bool holds(const json& list, const json& value) { return std::find(list.begin(), list.end(), value) != list.end(); }

bool has_repeats(const json& list) {
  for (std::size_t i = 0; i < list.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (list[i] == list[j]) return true;
  return false;
}

// Every value of `small` is in `large`.
bool within(const json& small, const json& large) {
  for (const json& v : small)
    if (!holds(large, v)) return false;
  return true;
}

// Two sweeps over the same keys, each a list of values.
bool same_keys(const json& a, const json& b) {
  if (!a.is_object() || !b.is_object() || a.size() != b.size()) return false;
  for (const auto& [key, list] : a.items())
    if (!b.contains(key) || !list.is_array() || !b[key].is_array()) return false;
  return true;
}

// Sweeps over the same keys whose lists, key by key, one holds the other's values: the same sweep
// at two stages of its growth (in either direction, or both).
bool sweeps_nested(const json& a, const json& b) {
  if (!same_keys(a, b)) return false;
  for (const auto& [key, list] : a.items())
    if (!within(list, b[key]) && !within(b[key], list)) return false;
  return true;
}

// Two designs alike but for their number of points.
bool designs_alike(const json& a, const json& b) {
  if (!a.is_object() || !b.is_object() || !a.contains("points") || !b.contains("points")) return false;
  json x = a, y = b;
  x.erase("points");
  y.erase("points");
  return x == y && a["points"].type() == b["points"].type();
}

// One design at two stages of its growth: a table whose points the other's extend, or a Sobol' or
// Halton design with more points (the first N of a sequence do not depend on N). A Latin
// hypercube's points all change with N: only equal ones.
bool designs_nested(const json& a, const json& b) {
  if (!designs_alike(a, b)) return false;
  const json &pa = a["points"], &pb = b["points"];
  if (pa.is_array()) {
    const json& shorter = pa.size() <= pb.size() ? pa : pb;
    const json& longer = pa.size() <= pb.size() ? pb : pa;
    return std::equal(shorter.begin(), shorter.end(), longer.begin());
  }
  return a.value("kind", "") != "latin-hypercube" || pa == pb;
}

std::size_t point_count(const json& design) {
  const json& p = design["points"];
  return p.is_array() ? p.size() : p.get<std::size_t>();
}

// The design's growth from `stored` to `now` (alike): a note, or the refusal of fewer points, of a
// Latin hypercube grown, of a table whose old points changed, or of a paired: false study.
std::string design_growth(const json& stored, const json& now, std::string& change) {
  const json &a = stored.at("design"), &b = now.at("design");
  const std::size_t was = point_count(a), is = point_count(b);
  if (is < was)
    return "/design/points: the database holds this design with " + std::to_string(was) +
           " points and the file gives " + std::to_string(is) +
           "; a study grows by cases but never loses one (give another --db, or --new)";
  if (a.value("kind", "") == "latin-hypercube")
    return "/design/points: a Latin hypercube of " + std::to_string(is) + " points shares no point with the one of " +
           std::to_string(was) +
           " (every stratum changes), so it cannot grow; use a Sobol' or Halton design to grow by points, or give "
           "another --db (or --new)";
  if (!designs_nested(a, b))
    return "/design/points: the first " + std::to_string(was) +
           " points differ from the stored design's; a table grows only by points appended after the old ones";
  if (!now.value("paired", true))
    return "/design/points: paired is false, so each case draws from streams keyed by its index, which a fresh run "
           "of the grown study would give differently; a study with paired: false cannot grow by cases";
  change += (change.empty() ? "" : "; ") + std::string("design ") + std::to_string(was) + " -> " + std::to_string(is) +
            " points";
  return "";
}

// The sweep's growth from `stored` to `now` (whose sweeps are nested): a note per key that gained
// values, or the refusal of a value removed, of repeated values, or of a paired: false study.
std::string sweep_growth(const json& stored, const json& now, std::string& change) {
  const json& a = stored.at("sweep");
  const json& b = now.at("sweep");
  for (const auto& [key, old] : a.items()) {
    const json& list = b.at(key);
    const std::string where = "/sweep/" + escape_pointer_token(key);
    for (const json& v : old)
      if (!holds(list, v))
        return where + ": the value " + shown(v) +
               " is gone; a study grows by cases but never loses one (its results stay in the database): put it "
               "back, or give another --db (or --new to replace it)";
    if (list.size() == old.size()) continue;
    if (has_repeats(old) || has_repeats(list))
      return where +
             ": a value appears twice, so a case is not known by its parameters alone; a study with a "
             "repeated sweep value cannot grow by cases (give another --db, or --new)";
    if (!now.value("paired", true))
      return where +
             ": paired is false, so each case draws from streams keyed by its index, which a fresh run of "
             "the grown study would give differently; a study with paired: false cannot grow by cases "
             "(give another --db, or --new)";
    change += (change.empty() ? "" : "; ") + std::string("sweep ") + key + " " + std::to_string(old.size()) + " -> " +
              std::to_string(list.size()) + " values";
  }
  return "";
}

}  // namespace

std::string difference_beyond_growth(const json& a, const json& b) {
  json x = without_growth(a), y = without_growth(b);
  if (x.contains("sweep") && y.contains("sweep") && sweeps_nested(x["sweep"], y["sweep"])) x["sweep"] = y["sweep"];
  if (x.contains("design") && y.contains("design") && designs_nested(x["design"], y["design"]))
    x["design"] = y["design"];
  return first_difference(x, y);
}

StudyComparison compare_studies(const json& stored, const json& now) {
  StudyComparison out;
  if (stored == now) return out;
  out.kind = StudyComparison::Kind::different;
  // The sweeps' values are compared below (a value removed is named there); the rest here.
  json x = without_growth(stored), y = without_growth(now);
  if (same_keys(x["sweep"], y["sweep"])) x["sweep"] = y["sweep"];
  if (x.contains("design") && y.contains("design") && designs_alike(x["design"], y["design"]))
    x["design"] = y["design"];
  if (const std::string where = first_difference(x, y); !where.empty()) {
    out.refusal = "the stored normalised study differs at " + where + " (stored " + value_at(stored, where) +
                  ", the file " + value_at(now, where) +
                  "); only a raised count (/realisations, /stopping/max_realisations), values added to a /sweep list "
                  "and /notes or /labels may change in a study that has results";
    return out;
  }
  std::string change;
  auto note = [&](const std::string& what) { change += (change.empty() ? "" : "; ") + what; };
  for (const char* pointer : kGrowingCounts) {
    const json::json_pointer p(pointer);
    if (!stored.contains(p) || !stored.at(p).is_number_integer()) continue;  // both have it, of one kind
    const auto was = stored.at(p).get<std::int64_t>(), is = now.at(p).get<std::int64_t>();
    if (is < was) {
      out.refusal = std::string(pointer) + ": the database holds this study with " + std::to_string(was) +
                    " and the file asks " + std::to_string(is) +
                    "; a study grows but never shrinks (its results stay in the database): set " + pointer +
                    " back to " + std::to_string(was) + " or more, or give another --db (or --new to replace it)";
      return out;
    }
    if (is > was) note(std::string(pointer).substr(1) + " " + std::to_string(was) + " -> " + std::to_string(is));
  }
  if (stored.contains("sweep") && stored["sweep"] != now["sweep"])
    if (std::string refusal = sweep_growth(stored, now, change); !refusal.empty()) {
      out.refusal = refusal;
      return out;
    }
  if (stored.contains("design") && stored["design"] != now["design"])
    if (std::string refusal = design_growth(stored, now, change); !refusal.empty()) {
      out.refusal = refusal;
      return out;
    }
  if (stored.value("notes", json()) != now.value("notes", json())) note("notes edited");
  if (stored.value("labels", json()) != now.value("labels", json())) note("labels edited");
  out.kind = StudyComparison::Kind::grown;
  out.change = change;
  return out;
}

int shard_of(int case_index, int replicate, int shards) {
  return static_cast<int>((static_cast<long long>(case_index) + replicate) % shards);
}

std::string case_identity(const json& case_spec) {
  json c = without_growth(case_spec);
  c.erase("sweep");
  c.erase("design");
  return c.dump();
}

void keep_case_indices(std::vector<StudyCase>& cases, const std::vector<std::pair<int, json>>& stored) {
  int next = 0;
  std::unordered_map<std::string, std::size_t> known;  // parameters (normalised text) -> position in stored
  for (std::size_t k = 0; k < stored.size(); ++k) {
    next = std::max(next, stored[k].first + 1);
    known.emplace(stored[k].second.dump(), k);
  }
  std::vector<bool> found(stored.size(), false);
  for (StudyCase& c : cases) {
    const auto it = known.find(c.parameters.dump());
    if (it == known.end()) {
      c.index = next++;
      continue;
    }
    c.index = stored[it->second].first;
    found[it->second] = true;
  }
  for (std::size_t k = 0; k < stored.size(); ++k)
    if (!found[k])
      throw InputError("case " + std::to_string(stored[k].first) + " " + stored[k].second.dump() +
                       " of the database is not a case of the study; a study grows by cases but never loses one");
  std::sort(cases.begin(), cases.end(), [](const StudyCase& a, const StudyCase& b) { return a.index < b.index; });
}

}  // namespace sdem
