#pragma once
/// Parameters declared once. A spec struct lists its fields in a static
/// `for_each_parameter(self, v)`: for each its name, value, SI unit, bound and one line of
/// meaning. Every pass over the fields follows that list: the engine's own check
/// (check_parameters, below, in the field names' words), and in the ensemble the study reader,
/// the normalised study it writes back and the tables of docs/STUDY.md (ensemble/study/keys.hpp).
///
/// A visitor `v` has these members (value types const for the passes that only read):
///   v.number(name, double& x, unit, Bound, meaning)
///   v.optional(name, std::optional<double>& x, unit, Bound, meaning)   absent: not set
///   v.count(name, Integer& x, min, max, meaning)         an integer in [min, max]
///   v.flag(name, bool& x, meaning)
///   v.choice(name, Enum& e, std::array<std::string_view, N> names, meaning)   e indexes names
///   v.text(name, std::string& s, meaning)
#include "engine/core/error.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

namespace sdem {

/// Where a number may lie: each end open, closed or absent; optionally one more value allowed
/// outside (a sentinel such as -1 = "the material's"); a note appended to the rule verbatim
/// (": why" or " (what 0 means)").
struct Bound {
  enum class End : unsigned char { none, open, closed };
  End lo_end = End::none, hi_end = End::none;
  double lo = 0.0, hi = 0.0;
  bool has_also = false;
  double also = 0.0;
  const char* note = "";

  /// Any finite number.
  static Bound any(const char* note = "") { return Bound{End::none, End::none, 0.0, 0.0, false, 0.0, note}; }
  /// x > lo.
  static Bound above(double lo, const char* note = "") {
    return Bound{End::open, End::none, lo, 0.0, false, 0.0, note};
  }
  /// x >= lo.
  static Bound at_least(double lo, const char* note = "") {
    return Bound{End::closed, End::none, lo, 0.0, false, 0.0, note};
  }
  /// lo < or <= x < or <= hi; `ends` is "()", "(]", "[)" or "[]".
  static Bound within(double lo, double hi, const char* ends, const char* note = "") {
    return Bound{
        ends[0] == '[' ? End::closed : End::open, ends[1] == ']' ? End::closed : End::open, lo, hi, false, 0.0, note};
  }
  /// The same, with `value` allowed too.
  Bound or_value(double value) const {
    Bound b = *this;
    b.has_also = true;
    b.also = value;
    return b;
  }

  bool admits(double x) const noexcept {
    if (!std::isfinite(x)) return false;
    if (has_also && x == also) return true;
    if (lo_end == End::open && !(x > lo)) return false;
    if (lo_end == End::closed && !(x >= lo)) return false;
    if (hi_end == End::open && !(x < hi)) return false;
    if (hi_end == End::closed && !(x <= hi)) return false;
    return true;
  }

  /// "must be > 0 Pa", "must be in (0, 1]", "must be a number": a half-line names the unit
  /// (none for "-" or ""), an interval does not.
  std::string rule(std::string_view unit) const {
    const bool named = !unit.empty() && unit != "-";
    std::string out;
    if (lo_end != End::none && hi_end != End::none) {
      out = std::string("must be in ") + (lo_end == End::closed ? "[" : "(") + to_text(lo) + ", " + to_text(hi) +
            (hi_end == End::closed ? "]" : ")");
    } else if (lo_end != End::none || hi_end != End::none) {
      const bool low = lo_end != End::none;
      const End end = low ? lo_end : hi_end;
      out =
          std::string("must be ") + (low ? ">" : "<") + (end == End::closed ? "=" : "") + " " + to_text(low ? lo : hi);
      if (named) out += " " + std::string(unit);
    } else {
      out = "must be a number";
      if (named) out += " [" + std::string(unit) + "]";
    }
    return out + note;
  }
};

namespace detail {

// The engine's check of a spec: the first field out of its bound, in the field's own name.
struct ParameterCheck {
  void number(const char* name, const double& x, const char* unit, const Bound& b, const char*) const {
    if (!b.admits(x)) throw InputError(std::string(name) + ": " + b.rule(unit) + " (got " + to_text(x) + ")");
  }
  void optional(const char* name, const std::optional<double>& x, const char* unit, const Bound& b,
                const char* meaning) const {
    if (x) number(name, *x, unit, b, meaning);
  }
  template <class T>
  void count(const char* name, const T& x, std::int64_t min, std::int64_t max, const char*) const {
    static_assert(std::is_integral_v<T>);
    bool ok;
    if constexpr (std::is_signed_v<T>)
      ok = static_cast<std::int64_t>(x) >= min && static_cast<std::int64_t>(x) <= max;
    else
      ok = (min <= 0 || static_cast<std::uint64_t>(x) >= static_cast<std::uint64_t>(min)) &&
           static_cast<std::uint64_t>(x) <= static_cast<std::uint64_t>(max);
    if (!ok)
      throw InputError(std::string(name) + ": must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                       "] (got " + std::to_string(x) + ")");
  }
  void flag(const char*, const bool&, const char*) const {}
  template <class E, std::size_t N>
  void choice(const char* name, const E& e, const std::array<std::string_view, N>&, const char*) const {
    if (static_cast<std::size_t>(e) >= N) throw InputError(std::string(name) + ": not one of its names");
  }
  void text(const char*, const std::string&, const char*) const {}
};

}  // namespace detail

/// Throws InputError("FIELD: must be ... (got X)") for the first field of `p` outside its bound;
/// with a `prefix`, "PREFIX/FIELD: ..." (the caller's name for where `p` came from).
template <class Spec>
void check_parameters(const Spec& p, const std::string& prefix = "") {
  try {
    Spec::for_each_parameter(p, detail::ParameterCheck{});
  } catch (const InputError& e) {
    if (prefix.empty()) throw;
    throw InputError(prefix + "/" + e.what());
  }
}

}  // namespace sdem
