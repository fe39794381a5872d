// Options end to end through the CLI: a run's summary.json repeats the run as a --config, and a
// stability experiment resumed with any option changed is refused, naming the option.
#include <gtest/gtest.h>

#include <string>

#include "support/cli.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::ReadJson;
using testing::ReadText;
using testing::RunCli;

fs::path Simulate(const fs::path& dir) {
  const CliResult r = RunCli(
      "simulate --preset slow --frames 45 --seed 2 --width 320 --height 240 --fx 250 --quiet --out " +
      (dir / "seq").string());
  EXPECT_EQ(r.exit_code, 0) << r.all();
  return dir / "seq" / "rs";
}

TEST(OptionsE2E, SummaryJsonRepeatsTheRunAsAConfig) {
  const fs::path dir = testing::ScratchDir("options_e2e_repeat");
  const fs::path seq = Simulate(dir);
  const CliResult a =
      RunCli("run --dataset " + seq.string() + " --out " + (dir / "a").string() +
             " --quiet --rolling-shutter rectify --affine --seed 3 --bootstrap-replay 20 --start 2 "
             "--max-frames 40 --readout 0.02 --no-loop-closure");
  ASSERT_EQ(a.exit_code, 0) << a.all();
  const nlohmann::json options = ReadJson(dir / "a" / "summary.json")["options"];
  EXPECT_EQ(options["rolling_shutter"]["mode"], "rectify");
  EXPECT_EQ(options["tracking"]["tracker"]["estimate_affine"], true);
  EXPECT_EQ(options["seed"], 3);
  EXPECT_EQ(options["bootstrap"]["replay_frames"], 20);
  EXPECT_EQ(options["input"]["start"], 2);
  EXPECT_EQ(options["input"]["readout_s"], 0.02);
  EXPECT_EQ(options["loop"]["enabled"], false);
  const CliResult b = RunCli("run --config " + (dir / "a" / "summary.json").string() + " --out " +
                             (dir / "b").string() + " --quiet");
  ASSERT_EQ(b.exit_code, 0) << b.all();
  EXPECT_EQ(ReadJson(dir / "b" / "summary.json")["options"], options);
  const std::string ta = ReadText(dir / "a" / "trajectory.txt");
  EXPECT_GT(ta.size(), 1000u);
  EXPECT_EQ(ReadText(dir / "b" / "trajectory.txt"), ta);
  // A flag given with the config wins over it.
  const CliResult c = RunCli("run --config " + (dir / "a" / "summary.json").string() + " --out " +
                             (dir / "c").string() + " --quiet --seed 4 --max-frames 25");
  ASSERT_EQ(c.exit_code, 0) << c.all();
  EXPECT_EQ(ReadJson(dir / "c" / "summary.json")["options"]["seed"], 4);
  EXPECT_EQ(ReadJson(dir / "c" / "summary.json")["frames"], 25);
}

TEST(OptionsE2E, StabilityResumedWithAnotherOptionIsRefusedNamingIt) {
  const fs::path dir = testing::ScratchDir("options_e2e_stability");
  const fs::path seq = Simulate(dir);
  const std::string base = "stability --dataset " + seq.string() + " --out " +
                           (dir / "stab").string() +
                           " --successes 1 --max-runs 1 --max-frames 30 --bootstrap-replay 0";
  const CliResult first = RunCli(base);
  ASSERT_EQ(first.exit_code, 0) << first.all();
  const CliResult same = RunCli(base);
  EXPECT_EQ(same.exit_code, 0) << same.all();
  EXPECT_NE(same.out.find("resuming"), std::string::npos) << same.all();
  const struct {
    const char* flags;
    const char* option;
  } changed[] = {{"--affine", "tracking.tracker.estimate_affine"},
                 {"--rolling-shutter rectify", "rolling_shutter.mode"},
                 {"--no-loop-closure", "loop.enabled"},
                 {"--runner threaded", "runner.mode"}};
  for (const auto& k : changed) {
    const CliResult r = RunCli(base + " " + k.flags);
    EXPECT_NE(r.exit_code, 0) << k.flags;
    EXPECT_NE(r.err.find("option " + std::string(k.option)), std::string::npos) << r.all();
  }
}

}  // namespace
}  // namespace rsslam
