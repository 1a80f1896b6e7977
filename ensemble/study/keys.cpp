#include "ensemble/study/keys.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sdem {

using nlohmann::json;

std::string show_json(const json& v) {
  std::string s = v.dump();
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

std::string doc_number(double x) {
  char buf[32];
  const double a = std::abs(x);
  if (a != 0.0 && (a >= 1e5 || a < 1e-3)) {
    std::snprintf(buf, sizeof buf, "%.6g", x);  // 5e+09 -> 5e9, 1e-06 -> 1e-6
    std::string s = buf;
    const auto e = s.find('e');
    if (e != std::string::npos) {
      std::string mantissa = s.substr(0, e), exponent = s.substr(e + 1);
      const bool negative = exponent[0] == '-';
      exponent.erase(0, exponent.find_first_not_of("+-"));
      exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
      return mantissa + "e" + (negative ? "-" : "") + exponent;
    }
    return s;
  }
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string concat(std::initializer_list<std::string_view> pieces) {
  std::string out;
  for (std::string_view p : pieces) out.append(p.data(), p.size());
  return out;
}

std::string doc_string(std::string_view s) { return concat({"`\"", s, "\"`"}); }

std::string doc_names(const std::vector<std::string_view>& names) {
  std::string out;
  for (std::string_view n : names) out += concat({out.empty() ? "" : ", ", "`", n, "`"});
  return out;
}

std::string doc_integer(std::int64_t x) {
  int zeros = 0;
  std::int64_t rest = x;
  while (rest >= 10 && rest % 10 == 0) {
    rest /= 10;
    ++zeros;
  }
  return rest == 1 && zeros >= 6 ? "1e" + std::to_string(zeros) : std::to_string(x);
}

std::string join_names(const std::vector<std::string>& names, const char* separator) {
  std::string out;
  for (const std::string& n : names) {
    if (!out.empty()) out += separator;
    out += n;
  }
  return out;
}

bool KeyReader::object(const json& v, const std::string& path, const std::vector<std::string>& allowed) {
  if (!v.is_object()) {
    error(path.empty() ? "/" : path, "must be an object (got " + show_json(v) + ")");
    return false;
  }
  for (const auto& [key, value] : v.items())
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end())
      error(path + "/" + key, "unknown key; allowed here: " + join_names(allowed));
  return true;
}

const json& KeyReader::child(const json& obj, const std::string& key) const {
  static const json empty = json::object();
  return obj.is_object() && obj.contains(key) ? obj.at(key) : empty;
}

double KeyReader::number(const json& obj, const std::string& path, const std::string& key, double fallback,
                         const Bound& bound, std::string_view unit) {
  if (!obj.is_object() || !obj.contains(key)) return fallback;
  const json& v = obj.at(key);
  if (!v.is_number()) {
    error(path + "/" + key, "must be a number (got " + show_json(v) + ")");
    return fallback;
  }
  const double x = v.get<double>();
  if (!bound.admits(x)) {
    error(path + "/" + key, bound.rule(unit) + " (got " + to_text(x) + ")");
    return fallback;
  }
  return x;
}

std::int64_t KeyReader::integer(const json& obj, const std::string& path, const std::string& key, std::int64_t fallback,
                                std::int64_t min, std::int64_t max) {
  if (!obj.is_object() || !obj.contains(key)) return fallback;
  const json& v = obj.at(key);
  if (!v.is_number_integer() && !v.is_number_unsigned()) {
    error(path + "/" + key, "must be an integer (got " + show_json(v) + ")");
    return fallback;
  }
  const auto x = v.get<std::int64_t>();
  if (x < min || x > max) {
    error(path + "/" + key,
          "must be in [" + std::to_string(min) + ", " + std::to_string(max) + "] (got " + std::to_string(x) + ")");
    return fallback;
  }
  return x;
}

std::string KeyReader::text(const json& obj, const std::string& path, const std::string& key,
                            const std::string& fallback) {
  if (!obj.is_object() || !obj.contains(key)) return fallback;
  const json& v = obj.at(key);
  if (!v.is_string()) {
    error(path + "/" + key, "must be a string (got " + show_json(v) + ")");
    return fallback;
  }
  return v.get<std::string>();
}

std::size_t KeyReader::choice(const json& obj, const std::string& path, const std::string& key, std::size_t fallback,
                              const std::vector<std::string>& names) {
  const std::string s = text(obj, path, key, names[fallback]);
  const auto it = std::find(names.begin(), names.end(), s);
  if (it == names.end()) {
    error(path + "/" + key, "must be one of " + join_names(names) + " (got \"" + s + "\")");
    return fallback;
  }
  return static_cast<std::size_t>(it - names.begin());
}

bool KeyReader::boolean(const json& obj, const std::string& path, const std::string& key, bool fallback) {
  if (!obj.is_object() || !obj.contains(key)) return fallback;
  const json& v = obj.at(key);
  if (!v.is_boolean()) {
    error(path + "/" + key, "must be true or false (got " + show_json(v) + ")");
    return fallback;
  }
  return v.get<bool>();
}

}  // namespace sdem
