#include "ensemble/study/json_reader.hpp"

#include "engine/core/error.hpp"

#include <cmath>
#include <iterator>
#include <map>
#include <vector>

namespace sdem {
namespace {

using nlohmann::json;

// A character iterator that publishes how far the lexer has read: nlohmann's SAX callbacks
// carry no position, the key callback in particular.
struct CountingIterator {
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;
  const char* p = nullptr;
  const char** published = nullptr;
  reference operator*() const { return *p; }
  CountingIterator& operator++() {
    ++p;
    if (published) *published = p;
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator old = *this;
    ++*this;
    return old;
  }
  bool operator==(const CountingIterator& o) const { return p == o.p; }
  bool operator!=(const CountingIterator& o) const { return p != o.p; }
};

std::string escape_token(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '~' ? std::string("~0") : c == '/' ? std::string("~1") : std::string(1, c);
  return out;
}

class StrictSax {
 public:
  StrictSax(json& root, const std::string& text, const char* const* cursor, std::vector<std::string>& errors)
      : root_(root), text_(text), cursor_(cursor), errors_(errors) {}

  bool null() { return add(json(nullptr)); }
  bool boolean(bool v) { return add(json(v)); }
  bool number_integer(json::number_integer_t v) { return add(json(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return add(json(v)); }
  bool number_float(json::number_float_t v, const std::string& text) {
    if (!std::isfinite(v)) return fail(pointer(true), "the number " + text + " is out of range of a double");
    return add(json(v));
  }
  bool string(std::string& v) { return add(json(std::move(v))); }
  bool binary(json::binary_t&) { return fail(pointer(true), "binary values are not JSON"); }

  bool start_object(std::size_t) {
    if (!open(json::object())) return false;
    keys_.emplace_back();
    return true;
  }
  bool key(std::string& k) {
    auto& seen = keys_.back();
    const std::size_t end = offset(), length = k.size() + 2;  // the key's opening quote, escapes aside
    const std::size_t here = end > length ? end - length : 0;
    const auto it = seen.find(k);
    if (it != seen.end()) {
      errors_.push_back(location(here) + ": " + container_pointer() + "/" + escape_token(k) + ": duplicate key \"" + k +
                        "\" (first at " + location(it->second) + "); a key may appear once in an object");
    } else {
      seen.emplace(k, here);
    }
    key_ = k;
    return true;
  }
  bool end_object() {
    keys_.pop_back();
    return close();
  }
  bool start_array(std::size_t) { return open(json::array()); }
  bool end_array() { return close(); }

  bool parse_error(std::size_t position, const std::string& /*last_token*/, const nlohmann::detail::exception& e) {
    std::string what = e.what();
    const auto bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    // nlohmann's text repeats the position ("parse error at line 1, column 5: "); ours leads.
    const auto colon = what.find(": ");
    if (what.rfind("parse error at line", 0) == 0 && colon != std::string::npos) what = what.substr(colon + 2);
    if (e.id == 406) {  // out_of_range: a number beyond a double
      const auto q0 = what.find('\''), q1 = what.rfind('\'');
      const std::string number = q0 != std::string::npos && q1 > q0 ? what.substr(q0 + 1, q1 - q0 - 1) : what;
      errors_.push_back(location(position > 0 ? position - 1 : 0) + ": " + pointer(true) + ": the number " + number +
                        " is out of range (a double reaches about 1.8e308)");
      return false;
    }
    errors_.push_back(location(position > 0 ? position - 1 : 0) + ": " + pointer(true) + ": not valid JSON: " + what);
    return false;
  }

 private:
  std::size_t offset() const { return static_cast<std::size_t>(*cursor_ - text_.data()); }

  std::string location(std::size_t at) const {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < at && i < text_.size(); ++i) {
      if (text_[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(column);
  }

  // The pointer of the container being filled ("" for the root).
  std::string container_pointer() const {
    std::string p;
    for (std::size_t i = 1; i < stack_.size(); ++i) p += "/" + path_[i];
    return p;
  }

  // The pointer of the container being filled, and with `next` of the value about to be added.
  std::string pointer(bool next) const {
    std::string p = container_pointer();
    if (next && !stack_.empty()) {
      const json& top = *stack_.back();
      p += '/';  // appended piece by piece: GCC 12 warns falsely on "/" + temporary (-Wstringop-overflow)
      p += top.is_array() ? std::to_string(top.size()) : escape_token(key_);
    }
    return p.empty() ? "/" : p;
  }

  bool fail(const std::string& where, const std::string& what) {
    errors_.push_back(location(offset() > 0 ? offset() - 1 : 0) + ": " + where + ": " + what);
    return false;
  }

  json* place(json&& v) {
    if (stack_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    json& top = *stack_.back();
    if (top.is_array()) {
      top.push_back(std::move(v));
      return &top.back();
    }
    json& slot = top[key_];  // a duplicate key's later value is dropped below (error recorded)
    slot = std::move(v);
    return &slot;
  }

  bool add(json&& v) {
    place(std::move(v));
    return true;
  }

  bool open(json&& container) {
    if (static_cast<int>(stack_.size()) >= kMaxJsonDepth)
      return fail(pointer(true),
                  "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels; a study needs a few");
    std::string token;
    if (!stack_.empty()) token = stack_.back()->is_array() ? std::to_string(stack_.back()->size()) : escape_token(key_);
    json* slot = place(std::move(container));
    stack_.push_back(slot);
    path_.push_back(token);
    return true;
  }

  bool close() {
    stack_.pop_back();
    path_.pop_back();
    return true;
  }

  json& root_;
  const std::string& text_;
  const char* const* cursor_;
  std::vector<std::string>& errors_;
  std::vector<json*> stack_;
  std::vector<std::string> path_;  // token of each open container (the root's is empty)
  std::vector<std::map<std::string, std::size_t>> keys_;
  std::string key_;
};

}  // namespace

json parse_json_strict(const std::string& text, const std::string& source) {
  const char* cursor = text.data();
  CountingIterator first{text.data(), &cursor}, last{text.data() + text.size(), nullptr};
  json root;
  std::vector<std::string> errors;
  StrictSax sax(root, text, &cursor, errors);
  json::sax_parse(first, last, &sax, json::input_format_t::json, true, false);
  if (!errors.empty()) {
    std::string all;
    for (const std::string& e : errors) all += (all.empty() ? "" : "\n") + source + ": " + e;
    // Free a deep partial tree iteratively-safe: the depth limit bounds it to kMaxJsonDepth.
    throw InputError(all);
  }
  return root;
}

}  // namespace sdem
