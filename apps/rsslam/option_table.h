// What comes from the options' one declaration (run_config.h, util/option_spec.h): the
// command-line flags, --config files, the JSON options block of summary.json (a valid config
// itself) and the comparison of two experiments' setups.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_config.h"

namespace rsslam::app {

// Every option as JSON, nested by group ("tracking": {"tracker": {...}}).
nlohmann::json ConfigToJson(const RunConfig& config);

// Sets the options a config file names (YAML, or JSON such as a run's summary.json, whose
// "options" block is read); the others keep their values. InputError "FILE:LINE: ..." on an
// unknown key (with the closest known one), a value of the wrong type or out of its range.
void ReadConfigFile(const std::string& path, RunConfig* config);

// The first option whose value differs between two ConfigToJson blocks (dotted key), or empty.
std::string FirstDifference(const nlohmann::json& a, const nlohmann::json& b);

// The flags of the options that declare one, on a subcommand. Parsing keeps the given values as
// text; Apply parses them into a config, in the flags' order of declaration, after defaults and
// the --config file.
class OptionFlags {
 public:
  // `skip`: flags left out (e.g. the commands that choose the seed themselves leave --seed out);
  // `only`, if not empty: just these; `repeatable`: flags that take several values (repeated or
  // as a comma list; a sweep), of which Apply and Config then need one chosen per flag;
  // `defaults`: the command's own defaults (listed in its help, and where Config starts).
  explicit OptionFlags(CLI::App* app, const std::vector<std::string>& skip = {},
                       const std::vector<std::string>& only = {},
                       const std::vector<std::string>& repeatable = {},
                       const RunConfig& defaults = RunConfig{});
  // `chosen`: the value of a repeatable flag (by flag) to use; one given value needs none.
  // InputError naming the flag on a bad value, or on several values and none chosen.
  void Apply(RunConfig* config, const std::map<std::string, std::string>& chosen = {}) const;
  // Whether the flag was given on the command line.
  bool Given(const std::string& flag) const;
  // The values given for a flag, in order (empty when not given; a bool's as "true"/"false").
  std::vector<std::string> Values(const std::string& flag) const;
  // The command's defaults, then the --config file (if `config_path` is not empty), then the
  // flags given.
  RunConfig Config(const std::string& config_path,
                   const std::map<std::string, std::string>& chosen = {}) const;

 private:
  struct Binding;
  std::vector<std::shared_ptr<Binding>> bindings_;
  RunConfig defaults_;
};

}  // namespace rsslam::app
