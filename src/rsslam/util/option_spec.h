// One declaration per option. Every Options struct lists its fields once, in a Visit member:
//
//   template <class V> void Visit(V& v) {
//     v(huber_k, Opt("huber_k", "Huber threshold on r / sigma (eq. 2.16)").Above(0));
//     v.Enum(mode, Opt("mode", "..."), ModeNames());   // EnumNames over a static array
//     v.Group(schedule, "schedule");  // a nested Options struct
//   }
//
// The field's initialiser is its default. Generic visitors make the rest from that list: the
// range checks (CheckOptionRanges below), the command-line flags, the config files and the
// options block of summary.json (apps/rsslam/option_table.h). An option with a flag is one a
// user sets on the command line; the others are set in a config file. A group visited with
// `flags` false lends none of its flags (a second copy of a struct, e.g. a tracker's options
// inside the loop closure's).
#pragma once

#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "rsslam/util/error.h"

namespace rsslam {

struct OptionSpec {
  const char* key = "";   // snake_case name within its group
  const char* help = "";  // one line
  const char* unit = "";  // "s", "px", "rad/s", ...; empty for plain numbers
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;  // bounds excluded
  const char* flag = nullptr;               // e.g. "--readout"; null: config only

  OptionSpec Unit(const char* u) const { return With([&](OptionSpec& s) { s.unit = u; }); }
  OptionSpec Min(double v) const { return With([&](OptionSpec& s) { s.min = v; }); }
  OptionSpec Max(double v) const { return With([&](OptionSpec& s) { s.max = v; }); }
  OptionSpec Range(double lo, double hi) const { return Min(lo).Max(hi); }
  OptionSpec Above(double v) const {
    return With([&](OptionSpec& s) { s.min = v, s.min_open = true; });
  }
  OptionSpec Below(double v) const {
    return With([&](OptionSpec& s) { s.max = v, s.max_open = true; });
  }
  OptionSpec Flag(const char* f) const { return With([&](OptionSpec& s) { s.flag = f; }); }

  // Whether `v` is inside the range; NaN never is, infinities only when a bound allows them.
  bool Contains(double v) const {
    if (std::isnan(v)) return false;
    if (min_open ? !(v > min) : !(v >= min)) return false;
    return max_open ? v < max : v <= max;
  }
  std::string RangeText() const;

 private:
  template <class F>
  OptionSpec With(F f) const {
    OptionSpec s = *this;
    f(s);
    return s;
  }
};

inline OptionSpec Opt(const char* key, const char* help) {
  OptionSpec s;
  s.key = key;
  s.help = help;
  return s;
}

// The names of an enum's values: a view of a static array (e.g. a function-local static).
template <class E>
class EnumNames {
 public:
  using Entry = std::pair<const char*, E>;
  template <size_t N>
  constexpr EnumNames(const Entry (&entries)[N]) : begin_(entries), end_(entries + N) {}  // NOLINT
  const Entry* begin() const { return begin_; }
  const Entry* end() const { return end_; }

 private:
  const Entry* begin_;
  const Entry* end_;
};

// The name of `value` in `names` ("?" if absent), and the value of `name` (false if absent).
template <class E>
const char* EnumName(E value, EnumNames<E> names) {
  for (const auto& [n, v] : names) {
    if (v == value) return n;
  }
  return "?";
}
template <class E>
bool EnumFromName(const std::string& name, EnumNames<E> names, E* value) {
  for (const auto& [n, v] : names) {
    if (name == n) {
      *value = v;
      return true;
    }
  }
  return false;
}
template <class E>
std::string EnumChoices(EnumNames<E> names) {
  std::string s;
  for (const auto& [n, v] : names) s += (s.empty() ? "" : " | ") + std::string(n);
  return s;
}

// Visits every option of `options` with its dotted key ("tracking.huber_k") and checks that
// numbers lie in their declared range. InputError "option KEY: expected ..., found ...".
class OptionRangeChecker {
 public:
  explicit OptionRangeChecker(std::string prefix = "") : prefix_(std::move(prefix)) {}
  template <class T>
  void operator()(T& field, const OptionSpec& spec) {
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      Check(static_cast<double>(field), spec);
    } else if constexpr (std::is_class_v<T> && !std::is_same_v<T, std::string>) {
      for (const auto& v : field) Check(static_cast<double>(v), spec);  // std::array
    }
  }
  template <class E>
  void Enum(E&, const OptionSpec&, EnumNames<E>) {}
  template <class S>
  void Group(S& group, const char* key, bool /*flags*/ = true) {
    const std::string saved = prefix_;
    prefix_ += std::string(key) + ".";
    group.Visit(*this);
    prefix_ = saved;
  }

 private:
  void Check(double v, const OptionSpec& spec) const;
  std::string prefix_;
};

template <class Options>
void CheckOptionRanges(const Options& options, const std::string& prefix = "") {
  Options copy = options;  // Visit is not const: the checker only reads
  OptionRangeChecker checker(prefix);
  copy.Visit(checker);
}

}  // namespace rsslam
