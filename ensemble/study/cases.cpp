// The cases of a study: the sweep's Cartesian product with the links applied, each case a study
// of its own (validated like one); and the reading of a study file or text.
#include "ensemble/study/reader.hpp"

#include "engine/core/error.hpp"
#include "ensemble/io/text.hpp"
#include "ensemble/study/json_reader.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

namespace sdem {

using nlohmann::json;

namespace {

// One InputError with every message, a line each (sorted and without repeats with `sort`).
void throw_if_any(std::vector<std::string> errors, bool sort) {
  if (errors.empty()) return;
  if (sort) {
    std::sort(errors.begin(), errors.end());
    errors.erase(std::unique(errors.begin(), errors.end()), errors.end());
  }
  std::string all;
  for (const std::string& e : errors) all += (all.empty() ? "" : "\n") + e;
  throw InputError(all);
}

// The links checked against the normalised study (both keys exist, same JSON type, the target is
// not swept, no cycle) and put in the order that applies a source before anything linked to it.
std::vector<std::pair<std::string, std::string>> ordered_links(const StudySpec& spec, const json& base) {
  std::vector<std::string> errors;
  std::map<std::string, std::string> source_of;
  for (const auto& [target, source] : spec.links) {
    const std::string where = "/links/" + escape_pointer_token(target);
    const json::json_pointer t(target), s(source);
    bool ok = true;
    for (const auto& [p, role] : {std::pair{t, "target"}, std::pair{s, "source"}})
      if (!base.contains(p)) {
        errors.push_back(where + ": the " + std::string(role) + " \"" + p.to_string() +
                         "\" names no key of the study (see docs/STUDY.md for the keys)");
        ok = false;
      }
    if (!ok) continue;
    if (target == source || target.rfind(source + "/", 0) == 0 || source.rfind(target + "/", 0) == 0) {
      errors.push_back(where + ": links a key to itself or to a part of itself (\"" + source + "\")");
      continue;
    }
    if (base.at(t).type() != base.at(s).type()) {
      errors.push_back(where + ": \"" + target + "\" is a " + base.at(t).type_name() + ", \"" + source + "\" a " +
                       base.at(s).type_name() + "; link keys of the same kind");
      continue;
    }
    for (const SweepParameter& p : spec.sweep)
      if (p.path == target || p.path.rfind(target + "/", 0) == 0 || target.rfind(p.path + "/", 0) == 0)
        errors.push_back(where + ": \"" + target + "\" is swept (\"" + p.path +
                         "\") and linked; a key takes its values from one of the two");
    source_of[target] = source;
  }
  // Depth-first from each target along its sources: a cycle returns to a target on the path.
  std::vector<std::pair<std::string, std::string>> order;
  std::map<std::string, int> state;  // 1 on the path, 2 done
  std::function<void(const std::string&, std::vector<std::string>&)> visit = [&](const std::string& target,
                                                                                 std::vector<std::string>& path) {
    if (state[target] == 2) return;
    if (state[target] == 1) {
      std::string cycle;
      for (auto it = std::find(path.begin(), path.end(), target); it != path.end(); ++it) cycle += *it + " <- ";
      errors.push_back("/links: a cycle, " + cycle + target + "; a key cannot take its value from itself");
      return;
    }
    state[target] = 1;
    path.push_back(target);
    if (const auto it = source_of.find(source_of.at(target)); it != source_of.end()) visit(it->first, path);
    path.pop_back();
    state[target] = 2;
    order.emplace_back(target, source_of.at(target));
  };
  for (const auto& [target, source] : source_of) {
    std::vector<std::string> path;
    visit(target, path);
  }
  throw_if_any(std::move(errors), true);
  return order;
}

// A case whose sweep changes the normal law keeps only the contact keys the study gives or the
// sweep sets: the others were the study law's defaults, and the case's own law fills in its own.
void refill_law_defaults(const StudySpec& spec, const json& base, json& doc) {
  if (!doc.contains("contact") || !doc["contact"].is_object()) return;
  json& contact = doc["contact"];
  if (contact.value("normal", json()) == base["contact"]["normal"]) return;
  for (const SweepParameter& p : spec.sweep)
    if (p.path == "/contact") return;  // the sweep gives the whole object
  std::vector<std::string> defaults;
  for (const auto& [key, value] : contact.items()) {
    if (key == "normal" || key == "rolling") continue;
    const bool written =
        std::find(spec.contact_written.begin(), spec.contact_written.end(), key) != spec.contact_written.end();
    const bool swept = std::any_of(spec.sweep.begin(), spec.sweep.end(), [&](const SweepParameter& p) {
      return p.path == "/contact/" + escape_pointer_token(key);
    });
    if (!written && !swept) defaults.push_back(key);
  }
  for (const std::string& key : defaults) contact.erase(key);
}

}  // namespace

std::vector<StudyCase> expand_cases(const StudySpec& spec) {
  json base = to_json(spec);
  base["sweep"] = json::object();
  base.erase("links");
  base.erase("labels");  // names of the sweep's values: a case has no sweep
  base.erase("design");
  // The design's points, each in each case of the sweep (the point varying fastest).
  const std::vector<json> points =
      spec.design ? design_points(*spec.design, spec.seed) : std::vector<json>{json::object()};
  const auto links = ordered_links(spec, base);
  std::size_t total = points.size();
  for (const SweepParameter& p : spec.sweep) {
    if (p.values.empty() || total > static_cast<std::size_t>(kMaxCases) / p.values.size())
      throw InputError("/sweep: more than " + std::to_string(kMaxCases) + " cases (or a parameter without values)");
    total *= p.values.size();
  }
  std::vector<StudyCase> cases;
  std::vector<std::string> errors;
  for (std::size_t c = 0; c < total; ++c) {
    json doc = base;
    StudyCase sc;
    sc.index = static_cast<int>(c);
    std::size_t rest = c / points.size();
    for (const auto& [path, value] : points[c % points.size()].items()) {
      const json::json_pointer ptr(path);
      if (!base.contains(ptr)) {
        errors.push_back("/design: \"" + path + "\" names no key of the study (see docs/STUDY.md for the keys)");
        continue;
      }
      doc[ptr] = value;
      sc.parameters[path] = value;
    }
    for (std::size_t i = spec.sweep.size(); i-- > 0;) {
      const SweepParameter& p = spec.sweep[i];
      const json& value = p.values[rest % p.values.size()];
      rest /= p.values.size();
      const json::json_pointer ptr(p.path);
      if (!base.contains(ptr)) {
        errors.push_back("/sweep: \"" + p.path + "\" names no key of the study (see docs/STUDY.md for the keys)");
        continue;
      }
      doc[ptr] = value;
      sc.parameters[p.path] = value;
    }
    refill_law_defaults(spec, base, doc);
    bool linked = true;
    for (const auto& [target, source] : links) {
      // A sweep of a parent (e.g. "/material" as a whole) may leave a case without the key.
      const json::json_pointer t(target), s(source);
      if (!doc.contains(s) || !doc.contains(t)) {
        errors.push_back("case " + std::to_string(c) + " " + sc.parameters.dump() + ": /links/" +
                         escape_pointer_token(target) + ": \"" + (doc.contains(s) ? target : source) +
                         "\" names no key in this case (the sweep replaced a part of the study that holds it)");
        linked = false;
        break;
      }
      doc[t] = doc[s];
    }
    if (!linked) {
      cases.push_back(std::move(sc));
      continue;
    }
    std::vector<std::string> case_errors;
    sc.spec = parse_study(doc, case_errors);
    for (const std::string& e : case_errors)
      errors.push_back("case " + std::to_string(c) + " " + sc.parameters.dump() + ": " + e);
    cases.push_back(std::move(sc));
  }
  throw_if_any(std::move(errors), true);
  return cases;
}

StudySpec read_study_file(const std::string& path, std::vector<StudyCase>* cases) {
  return read_study_text(read_file_bounded(path, kMaxStudyBytes, "a study file"), path, cases);
}

StudySpec read_study_text(const std::string& text, const std::string& source, std::vector<StudyCase>* cases) {
  if (text.size() > kMaxStudyBytes)
    throw InputError(source + ": " + std::to_string(text.size()) + " bytes; a study file is at most " +
                     std::to_string(kMaxStudyBytes) + " bytes");
  const json doc = parse_json_strict(text, source);
  std::vector<std::string> errors;
  StudySpec spec = parse_study(doc, errors);
  throw_if_any(std::move(errors), false);
  std::vector<StudyCase> expanded = expand_cases(spec);  // every case of the sweep must be valid too
  if (cases) *cases = std::move(expanded);
  return spec;
}

}  // namespace sdem
