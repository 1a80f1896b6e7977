#pragma once
/// Strict JSON for study files (nlohmann's SAX interface): every error names its line, column
/// and JSON pointer. Refused: syntax errors, numbers that overflow a double (1e999), nesting
/// deeper than kMaxJsonDepth, and duplicate keys (both places named: nlohmann's DOM parser
/// would keep the last one silently).
#include <nlohmann/json.hpp>

#include <string>

namespace sdem {

inline constexpr int kMaxJsonDepth = 64;

/// Parses `text` (from `source`, a path for messages); InputError listing every problem found
/// before the parse stopped.
nlohmann::json parse_json_strict(const std::string& text, const std::string& source);

}  // namespace sdem
