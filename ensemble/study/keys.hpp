#pragma once
/// The study file's side of the parameter lists (engine/core/parameter.hpp). A key list is a
/// type with a static `for_each_parameter(self, v)`: the engine's specs are their own lists, and
/// ensemble/study/sections.hpp declares the study's other keys the same way, plus `v.custom(...)`
/// for a key whose value is a structure of its own (read and written by its section). From one
/// list follow: reading a JSON object with every problem collected under its JSON pointer
/// (read_keys), the refusal of unknown keys (key_names), the normalised study (write_keys) and a
/// table of docs/STUDY.md (key_docs).
#include "engine/core/parameter.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sdem {

/// Reads values out of a JSON document and records each problem as "POINTER: what".
class KeyReader {
 public:
  explicit KeyReader(std::vector<std::string>& errors) : errors_(errors) {}

  void error(const std::string& path, const std::string& what) { errors_.push_back(path + ": " + what); }
  std::size_t error_count() const noexcept { return errors_.size(); }

  /// Whether `v` is an object; each key not in `allowed` is an error naming the allowed ones.
  bool object(const nlohmann::json& v, const std::string& path, const std::vector<std::string>& allowed);
  /// obj[key], or an empty object when obj is not an object or has no such key.
  const nlohmann::json& child(const nlohmann::json& obj, const std::string& key) const;

  double number(const nlohmann::json& obj, const std::string& path, const std::string& key, double fallback,
                const Bound& bound, std::string_view unit);
  std::int64_t integer(const nlohmann::json& obj, const std::string& path, const std::string& key,
                       std::int64_t fallback, std::int64_t min, std::int64_t max);
  std::string text(const nlohmann::json& obj, const std::string& path, const std::string& key,
                   const std::string& fallback);
  /// The index in `names` of the string at obj[key] (fallback when absent or not one of them).
  std::size_t choice(const nlohmann::json& obj, const std::string& path, const std::string& key, std::size_t fallback,
                     const std::vector<std::string>& names);
  bool boolean(const nlohmann::json& obj, const std::string& path, const std::string& key, bool fallback);

 private:
  std::vector<std::string>& errors_;
};

/// A value as messages quote it (40 characters at most).
std::string show_json(const nlohmann::json& v);
/// A number as docs/STUDY.md shows a default: 2650, 0.015, 5e9, 1e-6.
std::string doc_number(double x);
/// The pieces one after the other (appended: GCC 12 warns falsely on chains of + with literals).
std::string concat(std::initializer_list<std::string_view> pieces);
/// A name as docs/STUDY.md shows a string value: `"name"`; code_names: `a`, `b`, `c`.
std::string doc_string(std::string_view s);
std::string doc_names(const std::vector<std::string_view>& names);
/// An integer as docs/STUDY.md shows a bound: exact, or 1eN for a power of ten from 1e6 up.
std::string doc_integer(std::int64_t x);
/// "a, b, c".
std::string join_names(const std::vector<std::string>& names, const char* separator = ", ");

/// One row of a key table of docs/STUDY.md.
struct KeyDoc {
  std::string key, unit, default_value, range, meaning;
};

namespace keys {

// Reads each key of a list from one JSON object (keeps the value where the key is absent or bad).
struct Read {
  KeyReader& r;
  const nlohmann::json& v;
  const std::string& path;
  void number(const char* name, double& x, const char* unit, const Bound& b, const char*) const {
    x = r.number(v, path, name, x, b, unit);
  }
  void optional(const char* name, std::optional<double>& x, const char* unit, const Bound& b, const char*) const {
    if (v.is_object() && v.contains(name)) x = r.number(v, path, name, x.value_or(0.0), b, unit);
  }
  template <class T>
  void count(const char* name, T& x, std::int64_t min, std::int64_t max, const char*) const {
    x = static_cast<T>(r.integer(v, path, name, static_cast<std::int64_t>(x), min, max));
  }
  void flag(const char* name, bool& x, const char*) const { x = r.boolean(v, path, name, x); }
  template <class E, std::size_t N>
  void choice(const char* name, E& e, const std::array<std::string_view, N>& names, const char*) const {
    const std::vector<std::string> list(names.begin(), names.end());
    e = static_cast<E>(r.choice(v, path, name, static_cast<std::size_t>(e), list));
  }
  void text(const char* name, std::string& s, const char*) const { s = r.text(v, path, name, s); }
  void custom(const char*, const char*, const char*, const char*, const char*) const {}  // its section reads it
};

// Writes each key of a list into a JSON object (an integer keeps its type, an unset optional is left out).
struct Write {
  nlohmann::json& out;
  void number(const char* name, const double& x, const char*, const Bound&, const char*) const { out[name] = x; }
  void optional(const char* name, const std::optional<double>& x, const char*, const Bound&, const char*) const {
    if (x) out[name] = *x;
  }
  template <class T>
  void count(const char* name, const T& x, std::int64_t, std::int64_t, const char*) const {
    out[name] = x;
  }
  void flag(const char* name, const bool& x, const char*) const { out[name] = x; }
  template <class E, std::size_t N>
  void choice(const char* name, const E& e, const std::array<std::string_view, N>& names, const char*) const {
    out[name] = std::string(names[static_cast<std::size_t>(e)]);
  }
  void text(const char* name, const std::string& s, const char*) const { out[name] = s; }
  void custom(const char*, const char*, const char*, const char*, const char*) const {}  // its section writes it
};

// The names of a list's keys, in order.
struct Names {
  std::vector<std::string>& names;
  void number(const char* name, const double&, const char*, const Bound&, const char*) const { names.push_back(name); }
  void optional(const char* name, const std::optional<double>&, const char*, const Bound&, const char*) const {
    names.push_back(name);
  }
  template <class T>
  void count(const char* name, const T&, std::int64_t, std::int64_t, const char*) const {
    names.push_back(name);
  }
  void flag(const char* name, const bool&, const char*) const { names.push_back(name); }
  template <class E, std::size_t N>
  void choice(const char* name, const E&, const std::array<std::string_view, N>&, const char*) const {
    names.push_back(name);
  }
  void text(const char* name, const std::string&, const char*) const { names.push_back(name); }
  void custom(const char* name, const char*, const char*, const char*, const char*) const { names.push_back(name); }
};

// The docs table of a list, from a default-constructed spec (its defaults).
struct Docs {
  std::vector<KeyDoc>& rows;
  static std::string range_of(const Bound& b) {
    const std::string rule = b.rule("");
    return rule.rfind("must be in ", 0) == 0 ? rule.substr(11) : rule.rfind("must be ", 0) == 0 ? rule.substr(8) : rule;
  }
  void number(const char* name, const double& x, const char* unit, const Bound& b, const char* meaning) const {
    rows.push_back({name, unit, doc_number(x), range_of(b), meaning});
  }
  void optional(const char* name, const std::optional<double>& x, const char* unit, const Bound& b,
                const char* meaning) const {
    rows.push_back({name, unit, x ? doc_number(*x) : "none", range_of(b), meaning});
  }
  template <class T>
  void count(const char* name, const T& x, std::int64_t min, std::int64_t max, const char* meaning) const {
    rows.push_back({name, "-", std::to_string(x),
                    concat({"integer in [", doc_integer(min), ", ", doc_integer(max), "]"}), meaning});
  }
  void flag(const char* name, const bool& x, const char* meaning) const {
    rows.push_back({name, "-", x ? "`true`" : "`false`", "`true`, `false`", meaning});
  }
  template <class E, std::size_t N>
  void choice(const char* name, const E& e, const std::array<std::string_view, N>& names, const char* meaning) const {
    rows.push_back({name, "-", doc_string(names[static_cast<std::size_t>(e)]),
                    doc_names(std::vector<std::string_view>(names.begin(), names.end())), meaning});
  }
  void text(const char* name, const std::string& s, const char* meaning) const {
    rows.push_back({name, "-", doc_string(s), "string", meaning});
  }
  void custom(const char* name, const char* unit, const char* default_value, const char* range,
              const char* meaning) const {
    rows.push_back({name, unit, default_value, range, meaning});
  }
};

}  // namespace keys

/// Reads the keys of `List` from `obj` at `path` into `spec` (List = Spec for an engine spec).
template <class List, class Spec>
void read_keys(KeyReader& r, const nlohmann::json& obj, const std::string& path, Spec& spec) {
  List::for_each_parameter(spec, keys::Read{r, obj, path});
}
/// Writes the keys of `List` of `spec` into `out`.
template <class List, class Spec>
void write_keys(const Spec& spec, nlohmann::json& out) {
  List::for_each_parameter(spec, keys::Write{out});
}
/// The key names of `List`.
template <class List, class Spec = List>
std::vector<std::string> key_names(const Spec& spec = Spec{}) {
  std::vector<std::string> names;
  List::for_each_parameter(spec, keys::Names{names});
  return names;
}
/// The docs rows of `List`, with the defaults of `spec`.
template <class List, class Spec = List>
std::vector<KeyDoc> key_docs(const Spec& spec = Spec{}) {
  std::vector<KeyDoc> rows;
  List::for_each_parameter(spec, keys::Docs{rows});
  return rows;
}

}  // namespace sdem
