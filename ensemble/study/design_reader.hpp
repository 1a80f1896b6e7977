#pragma once
/// The readers of a study's "design" and "labels" (docs/STUDY.md, "design", "labels"), and the rules on pointers it
/// shares with the sweep and the links (reader.cpp).
#include "ensemble/study/keys.hpp"
#include "ensemble/study/study.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace sdem {

/// Why a key of the study as a whole cannot vary between cases, or "" when it may.
std::string unsweepable(const std::string& pointer);
/// A syntactically valid JSON pointer that starts with "/".
bool valid_pointer(const std::string& p);
/// Reads "design" into s.design (after the sweep and the links, which it must not overlap); each
/// problem an error through r, at its pointer.
void read_design(KeyReader& r, const nlohmann::json& doc, StudySpec& s);
/// Reads "labels" into s.labels (after the sweep, whose values they name; docs/STUDY.md, "labels").
void read_labels(KeyReader& r, const nlohmann::json& doc, StudySpec& s);

}  // namespace sdem
