#include "option_table.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdlib>
#include <set>
#include <sstream>
#include <type_traits>

#include "rsslam/util/error.h"

namespace rsslam::app {

EnumNames<BadFrame> BadFrameNames() {
  static const EnumNames<BadFrame>::Entry names[] = {{"skip", BadFrame::kSkip},
                                                     {"stop", BadFrame::kStop}};
  return names;
}

EnumNames<CloudMode> CloudModeNames() {
  static const EnumNames<CloudMode>::Entry names[] = {{"sparse", CloudMode::kSparse},
                                                      {"keyframes", CloudMode::kKeyframes},
                                                      {"full", CloudMode::kFull}};
  return names;
}

namespace {

template <class T>
struct IsStdArray : std::false_type {};
template <class T, size_t N>
struct IsStdArray<std::array<T, N>> : std::true_type {};

std::string Number(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

// Parses one scalar into `field`; the error, or empty.
template <class T>
std::string ParseScalar(const std::string& text, const OptionSpec& spec, T* field) {
  if constexpr (std::is_same_v<T, std::string>) {
    *field = text;
    return "";
  } else if constexpr (std::is_same_v<T, bool>) {
    static const std::set<std::string> yes = {"true", "1", "yes", "on"};
    static const std::set<std::string> no = {"false", "0", "no", "off"};
    if (yes.count(text)) *field = true;
    if (no.count(text)) *field = false;
    return yes.count(text) || no.count(text) ? "" : "expected true or false, found '" + text + "'";
  } else {
    char* end = nullptr;
    errno = 0;
    double v = 0;
    if constexpr (std::is_integral_v<T>) {
      const long long i = std::strtoll(text.c_str(), &end, 10);
      v = static_cast<double>(i);
      if (text.empty() || *end != '\0' || errno != 0)
        return "expected an integer, found '" + text + "'";
    } else {
      v = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || errno != 0) return "expected a number, found '" + text + "'";
    }
    if (!std::isfinite(v) || !spec.Contains(v)) {
      return "expected a value " + spec.RangeText() + ", found " + text;
    }
    if constexpr (std::is_integral_v<T>) {
      if (v < static_cast<double>(std::numeric_limits<T>::min()) ||
          v > static_cast<double>(std::numeric_limits<T>::max())) {
        return "expected an integer that fits, found " + text;
      }
    }
    *field = static_cast<T>(v);
    return "";
  }
}

template <class E>
std::string ParseEnum(const std::string& text, EnumNames<E> names, E* field) {
  if (EnumFromName(text, names, field)) return "";
  return "expected " + EnumChoices(names) + ", found '" + text + "'";
}

// A comma-separated list into a std::array (flags); a YAML sequence is read element-wise.
template <class T, size_t N>
std::string ParseList(const std::string& text, const OptionSpec& spec, std::array<T, N>* field) {
  std::array<T, N> out = *field;
  std::stringstream ss(text);
  std::string item;
  size_t n = 0;
  while (std::getline(ss, item, ',')) {
    if (n >= N) return "expected at most " + std::to_string(N) + " values";
    const std::string e = ParseScalar(item, spec, &out[n++]);
    if (!e.empty()) return e;
  }
  *field = out;
  return "";
}

// ---- JSON writing ----

class JsonWriter {
 public:
  explicit JsonWriter(nlohmann::json* out) : out_(out) {}
  template <class T>
  void operator()(T& field, const OptionSpec& spec) {
    (*out_)[spec.key] = field;
  }
  template <class E>
  void Enum(E& field, const OptionSpec& spec, EnumNames<E> names) {
    (*out_)[spec.key] = EnumName(field, names);
  }
  template <class S>
  void Group(S& group, const char* key, bool /*flags*/ = true) {
    nlohmann::json child = nlohmann::json::object();
    JsonWriter w(&child);
    group.Visit(w);
    (*out_)[key] = child;
  }

 private:
  nlohmann::json* out_;
};

// ---- config reading ----

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// Every dotted key of a tree, groups included ("tracking", "tracking.tracker", ...).
class KeyLister {
 public:
  template <class T>
  void operator()(T&, const OptionSpec& spec) {
    keys.push_back(prefix_ + spec.key);
  }
  template <class E>
  void Enum(E&, const OptionSpec& spec, EnumNames<E>) {
    keys.push_back(prefix_ + spec.key);
  }
  template <class S>
  void Group(S& group, const char* key, bool = true) {
    keys.push_back(prefix_ + key);
    const std::string saved = prefix_;
    prefix_ += std::string(key) + ".";
    group.Visit(*this);
    prefix_ = saved;
  }
  std::vector<std::string> keys;

 private:
  std::string prefix_;
};

std::string LastPart(const std::string& key) {
  const size_t dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

// The known key an unknown one most likely meant: its last part within two edits of the
// unknown's, the nearest first, then the one that shares the longest prefix.
std::string ClosestKey(const std::string& unknown, const std::vector<std::string>& keys) {
  std::string best;
  size_t best_d = 3, best_prefix = 0;
  for (const std::string& k : keys) {
    const size_t d = EditDistance(LastPart(unknown), LastPart(k));
    size_t prefix = 0;
    while (prefix < k.size() && prefix < unknown.size() && k[prefix] == unknown[prefix]) ++prefix;
    if (d < best_d || (d == best_d && prefix > best_prefix)) {
      best = k, best_d = d, best_prefix = prefix;
    }
  }
  return best;
}

class ConfigReader {
 public:
  ConfigReader(std::string path, YAML::Node node, std::string prefix,
               const std::vector<std::string>* all_keys)
      : path_(std::move(path)),
        node_(std::move(node)),
        prefix_(std::move(prefix)),
        all_keys_(all_keys) {}

  template <class T>
  void operator()(T& field, const OptionSpec& spec) {
    const YAML::Node value = Take(spec.key);
    if (!value) return;
    std::string error;
    if constexpr (IsStdArray<T>::value) {
      if (!value.IsSequence()) {
        error = "expected a list";
      } else {
        T out = field;
        for (size_t i = 0; i < value.size() && error.empty(); ++i) {
          if (i >= out.size()) error = "expected at most " + std::to_string(out.size()) + " values";
          if (error.empty()) error = ParseScalar(Scalar(value[i], spec), spec, &out[i]);
        }
        if (error.empty()) field = out;
      }
    } else {
      error = ParseScalar(Scalar(value, spec), spec, &field);
    }
    Fail(value, spec, error);
  }
  template <class E>
  void Enum(E& field, const OptionSpec& spec, EnumNames<E> names) {
    const YAML::Node value = Take(spec.key);
    if (value) Fail(value, spec, ParseEnum(Scalar(value, spec), names, &field));
  }
  template <class S>
  void Group(S& group, const char* key, bool /*flags*/ = true) {
    const YAML::Node child = Take(key);
    if (!child) return;
    if (!child.IsMap()) {
      throw InputError(path_, child.Mark().line + 1, prefix_ + key + ": expected a mapping");
    }
    ConfigReader reader(path_, child, prefix_ + key + ".", all_keys_);
    group.Visit(reader);
    reader.RejectUnknown();
  }
  // Every key of this mapping must have been an option.
  void RejectUnknown() const {
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (known_.count(key)) continue;
      const std::string best = ClosestKey(prefix_ + key, *all_keys_);
      throw InputError(path_, kv.first.Mark().line + 1,
                       "unknown option '" + prefix_ + key + "'" +
                           (best.empty() ? "" : "; did you mean '" + best + "'?"));
    }
  }

 private:
  YAML::Node Take(const char* key) {
    known_.insert(key);
    return node_[key];
  }
  std::string Scalar(const YAML::Node& value, const OptionSpec& spec) const {
    if (!value.IsScalar()) {
      throw InputError(path_, value.Mark().line + 1,
                       "option " + prefix_ + spec.key + ": expected a single value");
    }
    return value.Scalar();
  }
  void Fail(const YAML::Node& value, const OptionSpec& spec, const std::string& error) const {
    if (error.empty()) return;
    throw InputError(path_, value.Mark().line + 1, "option " + prefix_ + spec.key + ": " + error);
  }

  std::string path_;
  YAML::Node node_;
  std::string prefix_;
  const std::vector<std::string>* all_keys_;
  std::set<std::string> known_;
};

// ---- command-line flags ----

// The kind of value a flag takes, for its help line.
enum class FlagKind { kBool, kNumber, kInteger, kText, kChoice };

// Visits the options, calling f(spec, dotted key, kind, default text) for every option with a
// flag (in groups that lend their flags).
template <class F>
class FlagLister {
 public:
  explicit FlagLister(F f) : f_(std::move(f)) {}
  template <class T>
  void operator()(T& field, const OptionSpec& spec) {
    if (!spec.flag || !flags_) return;
    if constexpr (std::is_same_v<T, bool>) {
      f_(spec, prefix_ + spec.key, FlagKind::kBool, field ? "true" : "false");
    } else if constexpr (std::is_same_v<T, std::string>) {
      f_(spec, prefix_ + spec.key, FlagKind::kText, field);
    } else if constexpr (std::is_integral_v<T>) {
      f_(spec, prefix_ + spec.key, FlagKind::kInteger, Number(static_cast<double>(field)));
    } else if constexpr (std::is_arithmetic_v<T>) {
      f_(spec, prefix_ + spec.key, FlagKind::kNumber, Number(static_cast<double>(field)));
    }
  }
  template <class E>
  void Enum(E& field, const OptionSpec& spec, EnumNames<E> names) {
    if (spec.flag && flags_) f_(spec, prefix_ + spec.key, FlagKind::kChoice, EnumName(field, names));
  }
  template <class S>
  void Group(S& group, const char* key, bool flags = true) {
    const std::string saved = prefix_;
    const bool saved_flags = flags_;
    prefix_ += std::string(key) + ".";
    flags_ = flags_ && flags;
    group.Visit(*this);
    prefix_ = saved;
    flags_ = saved_flags;
  }

 private:
  F f_;
  std::string prefix_;
  bool flags_ = true;
};

// Sets the one option with dotted key `key` from `text`; the error, or empty.
class KeySetter {
 public:
  KeySetter(std::string key, std::string text) : key_(std::move(key)), text_(std::move(text)) {}
  template <class T>
  void operator()(T& field, const OptionSpec& spec) {
    if (prefix_ + spec.key != key_) return;
    found_ = true;
    if constexpr (IsStdArray<T>::value) {
      error_ = ParseList(text_, spec, &field);
    } else {
      error_ = ParseScalar(text_, spec, &field);
    }
  }
  template <class E>
  void Enum(E& field, const OptionSpec& spec, EnumNames<E> names) {
    if (prefix_ + spec.key != key_) return;
    found_ = true;
    error_ = ParseEnum(text_, names, &field);
  }
  template <class S>
  void Group(S& group, const char* key, bool /*flags*/ = true) {
    const std::string saved = prefix_;
    prefix_ += std::string(key) + ".";
    group.Visit(*this);
    prefix_ = saved;
  }
  bool found() const { return found_; }
  const std::string& error() const { return error_; }

 private:
  std::string key_, text_, prefix_;
  bool found_ = false;
  std::string error_;
};

}  // namespace

nlohmann::json ConfigToJson(const RunConfig& config) {
  RunConfig copy = config;
  nlohmann::json j = nlohmann::json::object();
  JsonWriter w(&j);
  copy.Visit(w);
  return j;
}

void ReadConfigFile(const std::string& path, RunConfig* config) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, 0, "cannot read the config file");
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, "not valid YAML or JSON: " + e.msg);
  }
  // A run's summary.json: its options block is the config.
  if (root.IsMap() && root["options"] && root["options"].IsMap()) root = root["options"];
  if (!root.IsMap()) throw InputError(path, 0, "expected a mapping of options");
  KeyLister lister;
  RunConfig defaults;
  defaults.Visit(lister);
  ConfigReader reader(path, root, "", &lister.keys);
  config->Visit(reader);
  reader.RejectUnknown();
}

std::string FirstDifference(const nlohmann::json& a, const nlohmann::json& b) {
  if (a.is_object() && b.is_object()) {
    std::set<std::string> keys;
    for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
    for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
    for (const std::string& k : keys) {
      if (!a.contains(k) || !b.contains(k)) return k;
      const std::string d = FirstDifference(a[k], b[k]);
      if (!d.empty()) return d == "." ? k : k + "." + d;
    }
    return "";
  }
  return a == b ? "" : ".";
}

struct OptionFlags::Binding {
  std::string flag, key;
  bool is_bool = false;
  std::string text;
  std::vector<std::string> texts;  // a repeatable flag's values
  bool repeatable = false;
  bool default_on = false, set_off_or_on = false, set_opposite = false;
  CLI::Option* option = nullptr;
  CLI::Option* opposite = nullptr;  // a bool's other flag
  bool given() const { return option->count() > 0 || (opposite && opposite->count() > 0); }
  // A bool's value: the listed flag flips the default, the opposite one restores it.
  std::string value() const {
    if (repeatable) {
      if (texts.size() != 1) {
        throw InputError("", 0,
                         flag + ": expected one value, found " + std::to_string(texts.size()));
      }
      return texts.front();
    }
    if (!is_bool) return text;
    if (option->count() > 0 && opposite->count() > 0) {
      throw InputError("", 0, flag + ": given both on and off");
    }
    return (option->count() > 0) != default_on ? "true" : "false";
  }
};

OptionFlags::OptionFlags(CLI::App* app, const std::vector<std::string>& skip,
                         const std::vector<std::string>& only,
                         const std::vector<std::string>& repeatable, const RunConfig& defaults)
    : defaults_(defaults) {
  auto listed = [](const std::vector<std::string>& list, const char* flag) {
    return std::find(list.begin(), list.end(), flag) != list.end();
  };
  auto add = [&](const OptionSpec& spec, const std::string& key, FlagKind kind,
                 const std::string& default_text) {
    if (listed(skip, spec.flag)) return;
    if (!only.empty() && !listed(only, spec.flag)) return;
    auto b = std::make_shared<Binding>();
    b->flag = spec.flag;
    b->key = key;
    b->is_bool = kind == FlagKind::kBool;
    const std::string help = spec.help + (*spec.unit ? std::string(" [") + spec.unit + "]" : "");
    if (b->is_bool) {
      // The flag that changes the default is listed (--affine, --no-loop-closure); its opposite
      // works too (after a --config that changed it) but is not listed.
      const std::string on = spec.flag, off = "--no-" + on.substr(2);
      const bool default_on = default_text == "true";
      b->option = app->add_flag(default_on ? off : on, b->set_off_or_on, help);
      b->opposite = app->add_flag(default_on ? on : off, b->set_opposite)->group("");
      b->default_on = default_on;
    } else {
      static const char* const kTypes[] = {"", "NUM", "INT", "TEXT", "MODE"};
      b->repeatable = listed(repeatable, spec.flag);
      b->option = b->repeatable
                      ? app->add_option(spec.flag, b->texts, help + " (several values: a sweep)")
                            ->delimiter(',')
                      : app->add_option(spec.flag, b->text, help);
      b->option->type_name(kTypes[static_cast<int>(kind)])->default_str(default_text);
    }
    bindings_.push_back(b);
  };
  FlagLister<decltype(add)> lister(add);
  defaults_.Visit(lister);
}

void OptionFlags::Apply(RunConfig* config, const std::map<std::string, std::string>& chosen) const {
  for (const auto& b : bindings_) {
    const auto pick = chosen.find(b->flag);
    if (!b->given() && pick == chosen.end()) continue;
    KeySetter setter(b->key, pick != chosen.end() ? pick->second : b->value());
    config->Visit(setter);
    RSSLAM_CHECK(setter.found());
    if (!setter.error().empty()) throw InputError("", 0, b->flag + ": " + setter.error());
  }
}

RunConfig OptionFlags::Config(const std::string& config_path,
                              const std::map<std::string, std::string>& chosen) const {
  RunConfig config = defaults_;
  if (!config_path.empty()) ReadConfigFile(config_path, &config);
  Apply(&config, chosen);
  return config;
}

bool OptionFlags::Given(const std::string& flag) const {
  for (const auto& b : bindings_) {
    if (b->flag == flag) return b->given();
  }
  return false;
}

std::vector<std::string> OptionFlags::Values(const std::string& flag) const {
  for (const auto& b : bindings_) {
    if (b->flag != flag || !b->given()) continue;
    return b->repeatable ? b->texts : std::vector<std::string>{b->value()};
  }
  return {};
}

}  // namespace rsslam::app
