#include "ensemble/study/growth.hpp"

#include "ensemble/study/reader.hpp"

#include <set>

namespace sdem {
namespace {

using nlohmann::json;

// The counts a study may raise without becoming another study, as JSON pointers.
constexpr const char* kGrowingCounts[] = {"/realisations", "/stopping/max_realisations"};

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

// The study without what growth may change: counts zeroed, notes removed.
json without_growth(json doc) {
  for (const char* pointer : kGrowingCounts) {
    const json::json_pointer p(pointer);
    if (doc.contains(p)) doc[p] = 0;
  }
  doc.erase("notes");
  return doc;
}

}  // namespace

std::string difference_beyond_growth(const json& a, const json& b) {
  return first_difference(without_growth(a), without_growth(b));
}

StudyComparison compare_studies(const json& stored, const json& now) {
  StudyComparison out;
  if (stored == now) return out;
  out.kind = StudyComparison::Kind::different;
  if (const std::string where = difference_beyond_growth(stored, now); !where.empty()) {
    out.refusal = "the stored normalised study differs at " + where + " (stored " + value_at(stored, where) +
                  ", the file " + value_at(now, where) +
                  "); only a raised count (/realisations, /stopping/max_realisations) and /notes may change in a "
                  "study that has results";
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
  if (stored.value("notes", json()) != now.value("notes", json())) note("notes edited");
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
  return c.dump();
}

}  // namespace sdem
