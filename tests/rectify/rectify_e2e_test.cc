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
  EXPECT_EQ(RunCli("simulate --texture procedural --preset fast --frames " + std::to_string(frames) + " --seed " +
                       std::to_string(seed) + " --width 320 --height 240 --fx 250 --quiet --out " +
                       (dir / "seq").string(),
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

// calibrate-readout (issue 8): on the fast preset simulated with a readout of 20 ms (between
// grid points 16.7 and 22.2 ms), the estimate is within the 10 %. Measured (sim seed 6,
// 100 frames, 640x480): 19.52 ms, mean cost 0.427 / 0.423 at 16.7 / 22.2 ms against 1.05 at 0
// and 0.94 at 33.3 ms. Bad arguments are one-line errors.
TEST(CalibrateReadoutCli, RecoversTheSimulatedReadoutWithinTenPercent) {
  const fs::path dir = testing::ScratchDir("calibrate_readout");
  std::string log;
  ASSERT_EQ(RunCli("simulate --texture procedural --preset fast --frames 100 --seed 6 --readout 0.020 --quiet --out " +
                       (dir / "seq").string(),
                   &log),
            0)
      << log;
  ASSERT_EQ(RunCli("calibrate-readout --dataset " + (dir / "seq" / "rs").string() + " --out " +
                       (dir / "cal").string() + " --jobs 2",
                   &log),
            0)
      << log;
  std::ifstream in(dir / "cal" / "readout.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["readout_s"].get<double>(), 0.020, 0.002) << log;
  EXPECT_FALSE(j["at_grid_edge"].get<bool>()) << log;
  EXPECT_LT(j["contrast"].get<double>(), 0.8) << log;  // the residual depends clearly on t_r
  ASSERT_EQ(j["candidates"].size(), 7u);
  for (const auto& c : j["candidates"]) EXPECT_EQ(c["lost_frames"].get<int>(), 0) << log;
  EXPECT_NE(log.find("readout_time_s:"), std::string::npos) << log;  // the calibration block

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
