// `rsslam demo` end to end: on a short simulated sequence the table with every setup, the report
// files and the cached sequence; on the default sequence the point of the project —
// rectification beats plain LSD-SLAM on a rolling-shutter sequence.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/cli.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using testing::ReadJson;
using testing::ReadText;
using testing::RunCli;

// 60 frames (2 s) of the slow preset with procedural textures (the demo's sequence before the
// hand-held default): enough for a map, a few seconds per run.
constexpr const char* kShort = " --preset slow --texture procedural --frames 60 --jobs 2";

TEST(DemoTest, ShortSequenceGivesTheTableWithEverySetupAndThePlots) {
  const fs::path dir = testing::ScratchDir("demo_table");
  std::string log;
  ASSERT_EQ(RunCli("demo --out " + dir.string() + kShort + " --successes 1 --max-runs 1", &log), 0)
      << log;
  const fs::path report = dir / "report";
  const nlohmann::json j = ReadJson(report / "table.json");
  const std::string md = ReadText(report / "table.md");
  const std::string svg = ReadText(report / "trajectories.svg");
  std::map<std::string, nlohmann::json> rows;
  for (const auto& row : j["setups"]) rows[row["setup"].get<std::string>()] = row;
  // The thesis' three setups, both rectification models and the rolling-shutter-aware mode.
  for (const std::string name :
       {"GS/off", "RS/off", "RS/rectify-rotation", "RS/rectify", "RS/aware"}) {
    ASSERT_TRUE(rows.count(name)) << name << "\n" << log;
    const auto& row = rows[name];
    EXPECT_NE(log.find(name), std::string::npos) << name;               // printed
    EXPECT_NE(md.find("| " + name + " |"), std::string::npos) << name;  // in the Markdown
    EXPECT_EQ(row["frames"], 60);
    ASSERT_FALSE(row["ate_rmse_m"].is_null()) << name;
    ASSERT_FALSE(row["hedborg_m2"].is_null()) << name;
    EXPECT_GT(row["ate_rmse_m"].get<double>(), 0.0);
    EXPECT_GT(row["frames_per_s"].get<double>(), 0.0);
    const auto& st = row["stability"];
    EXPECT_EQ(st["runs"].get<int>(), 1);
    EXPECT_EQ(st["successes"].get<int>() == 1, !st["mean_runs"].is_null());
    std::string label = name;
    label[2] = ' ';  // the plot's label has no '/'
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  // Global shutter, slow motion, 2 s: the reference setup must track within a few centimetres.
  EXPECT_LT(rows["GS/off"]["ate_rmse_m"].get<double>(), 0.05);
  EXPECT_EQ(rows["GS/off"]["lost"], 0);

  // The example frame: rectifying the RS frame with the true motion brings it closer to the GS
  // frame of the same time than the raw RS frame is.
  EXPECT_TRUE(fs::exists(report / "example_frame.png"));
  const auto& ex = j["example_frame"];
  EXPECT_GT(ex["rotation_during_readout_deg"].get<double>(), 0.1);
  EXPECT_LT(ex["mean_abs_grey_difference_rectified_vs_gs"].get<double>(),
            0.5 * ex["mean_abs_grey_difference_raw_vs_gs"].get<double>());

  // A second demo reuses the simulated sequence.
  ASSERT_EQ(
      RunCli("demo --out " + dir.string() + kShort + " --successes 1 --max-runs 1 --setups GS/off",
             &log),
      0)
      << log;
  EXPECT_NE(log.find("cached"), std::string::npos) << log;
}

// Issue 9's point of the demo: on the demo's rolling-shutter sequence of then (150 slow frames,
// sequence seed 1, procedural textures; 60 are too few, since only the 40 after the bootstrap
// are rectified and the margin there was within noise), rectification beats plain LSD-SLAM.
// Measured (run seed 0, sequence seeds 1 / 2 / 3): off 0.0368 / 0.0501 / 0.0415 m, rectify
// 0.0072 / 0.0240 / 0.0077 m, none lost. The bound of half keeps a margin of 2.5x on seed 1 and
// fails if rectification does nothing (both setups then track the same raw images: equal ATE).
TEST(DemoTest, RectifyBeatsOffOnTheSlowPresetSequence) {
  const fs::path dir = testing::ScratchDir("demo_rectify_vs_off");
  std::string log;
  ASSERT_EQ(RunCli("demo --out " + dir.string() +
                       " --preset slow --texture procedural --frames 150 --sequence-seed 1"
                       " --jobs 2 --successes 1 --max-runs 1 --setups RS/off RS/rectify",
                   &log),
            0)
      << log;
  const nlohmann::json j = ReadJson(dir / "report" / "table.json");
  std::map<std::string, nlohmann::json> rows;
  for (const auto& row : j["setups"]) rows[row["setup"].get<std::string>()] = row;
  ASSERT_TRUE(rows.count("RS/off") && rows.count("RS/rectify")) << log;
  EXPECT_EQ(rows["RS/rectify"]["frames"], 150);
  EXPECT_EQ(rows["RS/rectify"]["lost"], 0) << log;
  EXPECT_LE(rows["RS/rectify"]["lost"].get<int>(), rows["RS/off"]["lost"].get<int>());
  const double ate_off_m = rows["RS/off"]["ate_rmse_m"].get<double>();
  const double ate_rectify_m = rows["RS/rectify"]["ate_rmse_m"].get<double>();
  EXPECT_LT(ate_rectify_m, 0.5 * ate_off_m) << "off " << ate_off_m << " m, rectify "
                                            << ate_rectify_m << " m\n" << log;
  // Hedborg's error tells the same story.
  EXPECT_LT(rows["RS/rectify"]["hedborg_m2"].get<double>(),
            rows["RS/off"]["hedborg_m2"].get<double>());
}

TEST(DemoTest, BadSetupNameIsAnInputError) {
  const fs::path dir = testing::ScratchDir("demo_bad_setup");
  std::string log;
  EXPECT_EQ(RunCli("demo --out " + dir.string() + " --setups RS/sideways", &log), 2);
  EXPECT_NE(log.find("RS/sideways"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "cache"));  // refused before simulating anything
}

}  // namespace
}  // namespace rsslam
