// The option table (apps/rsslam/option_table.h): every option survives a trip through a config
// file, a config names its mistakes with the line, and setups compare option by option.
#include "option_table.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <string>

#include "support/test_paths.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

// Moves every option off its default, inside its range: numbers up (or down at the top of the
// range), booleans flipped, choices to the next one, text to a new value.
class Perturber {
 public:
  template <class T>
  void operator()(T& field, const OptionSpec& spec) {
    ++count;
    if constexpr (std::is_same_v<T, bool>) {
      field = !field;
    } else if constexpr (std::is_same_v<T, std::string>) {
      field = "changed_" + std::string(spec.key);
    } else if constexpr (std::is_arithmetic_v<T>) {
      field = Moved(field, spec);
    } else {
      for (auto& v : field) v = Moved(v, spec);  // std::array
    }
  }
  template <class E>
  void Enum(E& field, const OptionSpec&, EnumNames<E> names) {
    ++count;
    const auto* it = names.begin();
    while (it != names.end() && it->second != field) ++it;
    field = (it + 1 != names.end() ? it + 1 : names.begin())->second;
  }
  template <class S>
  void Group(S& group, const char*, bool = true) {
    group.Visit(*this);
  }
  int count = 0;

 private:
  template <class T>
  static T Moved(T v, const OptionSpec& spec) {
    const T up = static_cast<T>(v + (std::is_integral_v<T> ? 1 : 0.5 * (v == 0 ? 1 : v)));
    if (spec.Contains(static_cast<double>(up))) return up;
    const T down = static_cast<T>(v - (std::is_integral_v<T> ? 1 : 0.25 * (v == 0 ? 1 : v)));
    return spec.Contains(static_cast<double>(down)) ? down : v;
  }
};

fs::path Write(const std::string& name, const std::string& text) {
  const fs::path p = testing::ScratchDir("option_table_" + name) / "config.yaml";
  std::ofstream(p) << text;
  return p;
}

TEST(OptionTable, EveryOptionRoundTripsThroughAConfigFile) {
  RunConfig changed;
  Perturber perturb;
  changed.Visit(perturb);
  ASSERT_GT(perturb.count, 100);  // the whole tree, not a handful
  const nlohmann::json j = ConfigToJson(changed);
  EXPECT_NE(j, ConfigToJson(RunConfig{}));
  const fs::path p = Write("roundtrip", j.dump(2));
  RunConfig read;
  ReadConfigFile(p.string(), &read);
  EXPECT_EQ(FirstDifference(ConfigToJson(read), j), "");
  // Every option was moved: none is equal to its default after the trip.
  const nlohmann::json defaults = ConfigToJson(RunConfig{});
  std::function<int(const nlohmann::json&, const nlohmann::json&)> same = [&](const auto& a,
                                                                                const auto& b) {
    if (!a.is_object()) return a == b ? 1 : 0;
    int n = 0;
    for (auto it = a.begin(); it != a.end(); ++it) n += same(it.value(), b[it.key()]);
    return n;
  };
  EXPECT_EQ(same(ConfigToJson(read), defaults), 0);
}

TEST(OptionTable, ASummaryJsonIsAConfig) {
  RunConfig c;
  c.system.rolling_shutter.mode = system::RollingShutterMode::kAware;
  c.input.readout_s = 0.021;
  nlohmann::json summary = {{"frames", 10}, {"options", ConfigToJson(c)}};
  const fs::path p = Write("summary", summary.dump(2));
  RunConfig read;
  ReadConfigFile(p.string(), &read);
  EXPECT_EQ(read.system.rolling_shutter.mode, system::RollingShutterMode::kAware);
  EXPECT_EQ(read.input.readout_s, 0.021);
}

TEST(OptionTable, AMisspelledKeyIsRefusedWithItsLineAndTheClosestKey) {
  const fs::path p = Write("misspelled", "seed: 3\ntracking:\n  tracker:\n    huber_kk: 2\n");
  RunConfig c;
  try {
    ReadConfigFile(p.string(), &c);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.line(), 4) << what;
    EXPECT_NE(what.find("tracking.tracker.huber_kk"), std::string::npos) << what;
    EXPECT_NE(what.find("did you mean 'tracking.tracker.weights.huber_k'"), std::string::npos) << what;
  }
  const fs::path top = Write("misspelled_top", "rolling_shuter:\n  mode: aware\n");
  try {
    ReadConfigFile(top.string(), &c);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_NE(std::string(e.what()).find("did you mean 'rolling_shutter'"), std::string::npos)
        << e.what();
  }
}

TEST(OptionTable, AValueOfTheWrongKindOrOutOfRangeIsRefusedWithItsLine) {
  RunConfig c;
  const struct {
    const char* text;
    const char* needle;
    int line;
  } cases[] = {
      {"rolling_shutter:\n  mode: sideways\n", "expected off | rectify-rotation", 2},
      {"seed: many\n", "expected an integer", 1},
      {"tracking:\n  tracker:\n    weights:\n      huber_k: -1\n", "expected a value > 0",
       4},
      {"tracking:\n  tracker:\n    schedule:\n      max_iterations: [1, x]\n", "expected an integer",
       4},
      {"input: 3\n", "input: expected a mapping", 1},
  };
  for (const auto& k : cases) {
    const fs::path p = Write("wrong", k.text);
    try {
      ReadConfigFile(p.string(), &c);
      ADD_FAILURE() << "accepted: " << k.text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), k.line) << e.what();
      EXPECT_NE(std::string(e.what()).find(k.needle), std::string::npos) << e.what();
    }
  }
}

TEST(OptionTable, FirstDifferenceNamesTheOption) {
  RunConfig a, b;
  b.system.tracking.tracker.estimate_affine = true;
  EXPECT_EQ(FirstDifference(ConfigToJson(a), ConfigToJson(a)), "");
  EXPECT_EQ(FirstDifference(ConfigToJson(a), ConfigToJson(b)), "tracking.tracker.estimate_affine");
  nlohmann::json older = ConfigToJson(a);
  older.erase("bootstrap");
  EXPECT_EQ(FirstDifference(older, ConfigToJson(a)), "bootstrap");
}

TEST(OptionTable, FlagsOverrideTheConfigFile) {
  CLI::App app;
  OptionFlags flags(&app);
  const fs::path p = Write("flags", "rolling_shutter:\n  mode: rectify\nseed: 4\n");
  app.parse(std::vector<std::string>{"aware", "--rolling-shutter", "--affine"});
  const RunConfig c = flags.Config(p.string());
  EXPECT_EQ(c.system.rolling_shutter.mode, system::RollingShutterMode::kAware);
  EXPECT_TRUE(c.system.tracking.tracker.estimate_affine);
  EXPECT_EQ(c.system.seed, 4u);  // from the file
  EXPECT_TRUE(flags.Given("--rolling-shutter"));
  EXPECT_FALSE(flags.Given("--seed"));
}

TEST(OptionTable, ACommandsOwnDefaultsAreListedAndWhereItsConfigStarts) {
  CLI::App app;
  RunConfig defaults;
  defaults.system.rolling_shutter.mode = system::RollingShutterMode::kRectify;
  OptionFlags flags(&app, {}, {}, {}, defaults);
  EXPECT_NE(app.help().find("--rolling-shutter MODE=rectify"), std::string::npos) << app.help();
  app.parse(std::vector<std::string>{"3", "--seed"});
  EXPECT_EQ(flags.Config("").system.rolling_shutter.mode, system::RollingShutterMode::kRectify);
  // A config file still sets it.
  const fs::path p = Write("defaults", "rolling_shutter:\n  mode: aware\n");
  EXPECT_EQ(flags.Config(p.string()).system.rolling_shutter.mode,
            system::RollingShutterMode::kAware);
}

TEST(OptionTable, ABadFlagValueNamesTheFlag) {
  CLI::App app;
  OptionFlags flags(&app);
  app.parse(std::vector<std::string>{"-2", "--readout"});
  try {
    flags.Config("");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--readout: expected a value in [-1, 1]"),
              std::string::npos)
        << e.what();
  }
}

TEST(OptionTable, ARepeatableFlagTakesAListOrRepeatsAndNeedsOneChosen) {
  CLI::App app;
  OptionFlags flags(&app, {}, {}, {"--rolling-shutter", "--readout"});
  // CLI11 takes the words last first: --rolling-shutter off,aware --rolling-shutter rectify
  // --readout 0.02.
  app.parse(std::vector<std::string>{"0.02", "--readout", "rectify", "--rolling-shutter",
                                     "off,aware", "--rolling-shutter"});
  EXPECT_EQ(flags.Values("--rolling-shutter"),
            (std::vector<std::string>{"off", "aware", "rectify"}));
  EXPECT_EQ(flags.Values("--readout"), std::vector<std::string>{"0.02"});
  EXPECT_TRUE(flags.Values("--seed").empty());
  // One value needs no choice; several do, and the error names the flag.
  try {
    flags.Config("");
    FAIL() << "accepted three modes without a choice";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--rolling-shutter: expected one value, found 3"),
              std::string::npos)
        << e.what();
  }
  const RunConfig c = flags.Config("", {{"--rolling-shutter", "aware"}});
  EXPECT_EQ(c.system.rolling_shutter.mode, system::RollingShutterMode::kAware);
  EXPECT_EQ(c.input.readout_s, 0.02);
  // A chosen value is checked like a given one.
  EXPECT_THROW(flags.Config("", {{"--rolling-shutter", "sideways"}}), InputError);
}

}  // namespace
}  // namespace rsslam::app
