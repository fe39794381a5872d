// Rolling-shutter rectification end to end through the CLI: `rsslam rectify` on a simulated
// sequence against the simulator's global-shutter frames, and the system in every
// --rolling-shutter mode on the simulator and on TUM fr3_teddy.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "rsslam/eval/evaluate.h"
#include "rsslam/image/image_io.h"
#include "rsslam/io/trajectory_io.h"
#include "support/cli.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;

std::string FrameName(int k) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", k);
  return name;
}

// A small fast sequence (quarter VGA) in a scratch folder of its own.
fs::path SimulateFast(const std::string& name, int frames, int seed) {
  const fs::path dir = testing::ScratchDir("rectify_e2e_" + name);
  std::string log;
  EXPECT_EQ(RunCli("simulate --texture procedural --preset fast --frames " +
                       std::to_string(frames) + " --seed " + std::to_string(seed) +
                       " --width 320 --height 240 --fx 250 --quiet --out " + (dir / "seq").string(),
                   &log),
            0)
      << log;
  return dir;
}

struct Rms {
  double raw = 0, rectified = 0;
};

// Photometric RMS against the GS frame over the pixels the rectified frame sees (non-zero) and
// away from the border.
Rms CompareToGlobalShutter(const fs::path& gs, const fs::path& rs, const fs::path& rect) {
  const ImageF g = LoadImageGrey(gs.string()).grey, r = LoadImageGrey(rs.string()).grey,
               c = LoadImageGrey(rect.string()).grey;
  double sr = 0, sc = 0;
  long n = 0;
  for (int y = 8; y < g.height() - 8; ++y) {
    for (int x = 8; x < g.width() - 8; ++x) {
      if (c(x, y) == 0.0f) continue;
      sr += std::pow(r(x, y) - g(x, y), 2);
      sc += std::pow(c(x, y) - g(x, y), 2);
      ++n;
    }
  }
  EXPECT_GT(n, g.width() * g.height() / 2);
  return {std::sqrt(sr / n), std::sqrt(sc / n)};
}

TEST(RectifyCli, GroundTruthMotionBringsRollingShutterFramesCloserToGlobalShutter) {
  const fs::path dir = SimulateFast("cli_truth", 12, 5);
  const fs::path seq = dir / "seq";
  for (const std::string traj : {"groundtruth_dense.txt", "groundtruth.txt"}) {
    const fs::path out = dir / ("rect_" + traj);
    std::string log;
    ASSERT_EQ(
        RunCli("rectify --dataset " + (seq / "rs").string() + " --trajectory " +
                   (seq / "rs" / traj).string() + " --plane-depth 2 --quiet --out " + out.string(),
               &log),
        0)
        << log;
    // A dataset of its own: every frame, its times and a global-shutter camera.
    std::ifstream times(out / "times.txt");
    int lines = 0;
    for (std::string line; std::getline(times, line);) ++lines;
    EXPECT_EQ(lines, 12);
    std::ifstream yaml(out / "camera.yaml");
    std::stringstream y;
    y << yaml.rdbuf();
    EXPECT_EQ(y.str().find("rolling_shutter"), std::string::npos);
    int moving = 0;
    for (int k = 0; k < 12; ++k) {
      const Rms r = CompareToGlobalShutter(seq / "gs" / "images" / FrameName(k),
                                           seq / "rs" / "images" / FrameName(k),
                                           out / "images" / FrameName(k));
      if (r.raw < 4.0) continue;  // hardly any motion in this frame
      // With one pose per frame the last frame's readout is extrapolated from the segment before.
      if (traj == "groundtruth.txt" && k == 11) {
        EXPECT_LT(r.rectified, r.raw);
        continue;
      }
      ++moving;
      // 8-bit rounding, bilinear resampling and the plane model's depth error remain.
      EXPECT_LT(r.rectified, 0.4 * r.raw) << traj << " frame " << k;
    }
    EXPECT_GE(moving, 6) << traj;
  }
}

TEST(RectifyCli, ZeroReadoutLeavesEveryImageUnchanged) {
  const fs::path dir = SimulateFast("cli_zero", 4, 2);
  const fs::path seq = dir / "seq" / "rs";
  std::string log;
  ASSERT_EQ(RunCli("rectify --dataset " + seq.string() + " --trajectory " +
                       (seq / "groundtruth.txt").string() + " --readout 0 --quiet --out " +
                       (dir / "out").string(),
                   &log),
            0)
      << log;
  for (int k = 0; k < 4; ++k) {
    const ImageF a = LoadImageGrey((seq / "images" / FrameName(k)).string()).grey;
    const ImageF b = LoadImageGrey((dir / "out" / "images" / FrameName(k)).string()).grey;
    ASSERT_EQ(a.width(), b.width());
    double max_diff = 0;
    for (int y = 0; y < a.height(); ++y)
      for (int x = 0; x < a.width(); ++x)
        max_diff = std::max<double>(max_diff, std::abs(a(x, y) - b(x, y)));
    EXPECT_EQ(max_diff, 0.0) << "frame " << k;
  }
}

TEST(RectifyCli, FramesOutsideTheTrajectoryAreLeftOutAndBadInputIsOneLine) {
  const fs::path dir = SimulateFast("cli_bad", 10, 3);
  const fs::path seq = dir / "seq" / "rs";
  // An estimate that lost frames 4..7: those are not rectified (no motion known there), nor is
  // frame 3, whose readout ends inside the gap.
  const TrajectoryFile gt = ReadTumTrajectory((seq / "groundtruth.txt").string());
  Trajectory partial;
  for (int k : {0, 1, 2, 3, 8, 9}) partial.push_back(gt.poses[k]);
  WriteTumTrajectory((dir / "partial.txt").string(), partial);
  std::string log;
  ASSERT_EQ(RunCli("rectify --dataset " + seq.string() + " --trajectory " +
                       (dir / "partial.txt").string() + " --quiet --out " + (dir / "out").string(),
                   &log),
            0)
      << log;
  EXPECT_NE(log.find("rectified 5"), std::string::npos) << log;
  EXPECT_NE(log.find("not covered by the trajectory 5"), std::string::npos) << log;

  EXPECT_EQ(RunCli("rectify --dataset " + seq.string() + " --trajectory " +
                       (seq / "groundtruth.txt").string() + " --model sideways --out " +
                       (dir / "x").string(),
                   &log),
            2);
  EXPECT_NE(log.find("--model"), std::string::npos) << log;
  EXPECT_EQ(RunCli("rectify --dataset " + seq.string() + " --trajectory " +
                       (dir / "missing.txt").string() + " --out " + (dir / "y").string(),
                   &log),
            2);
  EXPECT_NE(log.find("missing.txt"), std::string::npos) << log;
  EXPECT_EQ(RunCli("rectify --dataset " + seq.string() + " --trajectory " +
                       (seq / "groundtruth.txt").string() + " --readout -1.5 --out " +
                       (dir / "z").string(),
                   &log),
            2);
  EXPECT_NE(log.find("--readout"), std::string::npos) << log;
}

// calibrate-readout on the medium preset simulated with a readout of 20 ms, scored by rectified
// tracking (the default): within 5 % of the truth, with a confidence interval that holds it and a single-dip
// curve; the candidates of --max 0.04 at or above the 30 fps sequence's frame interval are not
// run (and said so); the table is sorted by readout. The aware criterion's interval holds the
// truth too. Bad arguments are one-line errors. The accuracy over presets and
// readouts is measured by scripts/calibrate_readout_accuracy.sh (docs/calibration.md).
TEST(CalibrateReadoutCli, RecoversTheSimulatedReadoutWithItsInterval) {
  const fs::path dir = testing::ScratchDir("calibrate_readout");
  std::string log;
  ASSERT_EQ(RunCli("simulate --texture procedural --preset medium --frames 100 --seed 0 "
                   "--readout 0.020 --quiet --out " +
                       (dir / "seq").string(),
                   &log),
            0)
      << log;
  const testing::CliResult r = testing::RunCli(
      "calibrate-readout --dataset " + (dir / "seq" / "rs").string() + " --out " +
      (dir / "cal").string() + " --jobs 2 --max 0.04 --steps 8 --quiet --rolling-shutter rectify");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  EXPECT_NE(r.err.find("2 candidate readouts at or above the frame interval (33.3 ms"),
            std::string::npos)
      << r.err;
  std::ifstream in(dir / "cal" / "readout.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const double t_r = j["readout_s"].get<double>();
  EXPECT_NEAR(t_r, 0.020, 0.001) << r.out;
  EXPECT_LE(j["interval_s"][0].get<double>(), 0.020) << r.out;
  EXPECT_GE(j["interval_s"][1].get<double>(), 0.020) << r.out;
  EXPECT_EQ(j["shape"], "single dip") << r.out;
  EXPECT_TRUE(j["refined"].get<bool>()) << r.out;
  EXPECT_GT(j["spread"].get<double>(), 0.5) << r.out;  // the cost depends clearly on t_r
  double previous = -1;
  for (const auto& c : j["candidates"]) {
    const double t = c["readout_s"].get<double>();
    EXPECT_GT(t, previous);  // sorted
    EXPECT_LT(t, 1.0 / 30);  // none at or above the frame interval
    EXPECT_EQ(c["lost_frames"].get<int>(), 0) << r.out;
    previous = t;
  }
  EXPECT_EQ(j["candidates"].size(), 10u);  // 6 of the grid below 33.3 ms, 4 of the zoom
  EXPECT_NE(r.out.find("readout_time_s:"), std::string::npos) << r.out;  // the calibration block
  EXPECT_NE(r.out.find("% interval"), std::string::npos) << r.out;

  const testing::CliResult aware =
      testing::RunCli("calibrate-readout --dataset " + (dir / "seq" / "rs").string() + " --out " +
                      (dir / "aware").string() +
                      " --jobs 2 --max 0.04 --steps 8 --quiet --rolling-shutter aware");
  ASSERT_EQ(aware.exit_code, 0) << aware.all();
  std::ifstream aware_in(dir / "aware" / "readout.json");
  const nlohmann::json a = nlohmann::json::parse(aware_in);
  EXPECT_EQ(a["rolling_shutter"], "aware") << aware.out;
  EXPECT_NEAR(a["readout_s"].get<double>(), 0.020, 0.002) << aware.out;
  EXPECT_LE(a["interval_s"][0].get<double>(), 0.020) << aware.out;
  EXPECT_GE(a["interval_s"][1].get<double>(), 0.020) << aware.out;
  EXPECT_EQ(a["shape"], "single dip") << aware.out;

  EXPECT_EQ(RunCli("calibrate-readout --dataset " + (dir / "seq" / "rs").string() + " --out " +
                       (dir / "bad").string() + " --rolling-shutter off",
                   &log),
            2);
  EXPECT_NE(log.find("--rolling-shutter"), std::string::npos) << log;
  EXPECT_EQ(RunCli("calibrate-readout --dataset " + (dir / "seq" / "rs").string() + " --out " +
                       (dir / "bad").string() + " --min 0.02 --max 0.01",
                   &log),
            2);
  EXPECT_NE(log.find("readout range"), std::string::npos) << log;
}

// TUM fr3_teddy: a Kinect (rolling shutter, readout unknown). Every mode must run to the end and
// account for every frame; the ATE per mode and readout is recorded by the experiment, not here.
TEST(RectifyTeddy, EveryModeRunsToTheEnd) {
  RSSLAM_REQUIRE_DATA("tum-fr3-teddy-first200");
  const fs::path data = testing::SharedDataDir() / "tum-fr3-teddy-first200";
  const fs::path calib =
      testing::SourceDir() / "tests" / "fixtures" / "calib" / "tum3_pinhole.yaml";
  const fs::path dir = testing::ScratchDir("rectify_e2e_teddy");
  for (const std::string mode : {"off", "rectify-rotation", "rectify", "aware"}) {
    const fs::path out = dir / mode;
    std::string log;
    ASSERT_EQ(RunCli("run --dataset " + data.string() + " --calib " + calib.string() +
                         " --allow-missing-tail --max-frames 30 --readout 0.022 --quiet "
                         "--rolling-shutter " +
                         mode + " --out " + out.string(),
                     &log),
              0)
        << mode << ": " << log;
    std::ifstream in(out / "summary.json");
    const nlohmann::json summary = nlohmann::json::parse(in);
    EXPECT_EQ(summary["frames"].get<int>(), 30) << mode;
    EXPECT_EQ(summary["tracked"].get<int>() + summary["lost"].get<int>(), 30) << mode;
    EXPECT_EQ(summary["options"]["rolling_shutter"]["mode"].get<std::string>(), mode);
  }
}

}  // namespace
}  // namespace rsslam
