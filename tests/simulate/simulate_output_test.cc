// `rsslam simulate` writes two complete datasets whose files agree with the library's own
// trajectory and renderer (geometry checks, not stored images).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "rsslam/image/image_io.h"
#include "rsslam/sim/sim.h"
#include "rsslam/util/text.h"
#include "support/cli.h"

namespace rsslam::testing {
namespace {

namespace fs = std::filesystem;

std::vector<std::vector<std::string>> DataLines(const fs::path& file) {
  std::vector<std::vector<std::string>> out;
  for (const std::string& line : ReadLines(file.string())) {
    if (line.empty() || line[0] == '#') continue;
    out.push_back(SplitFields(line));
  }
  return out;
}

std::string ReadAll(const fs::path& file) {
  std::ifstream f(file);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(SimulateOutput, WritesGlobalAndRollingShutterDatasetsOfTheSameMotion) {
  const auto dir = ScratchDir("simulate_out");
  const fs::path out = dir / "seq";
  const CliResult r = RunCli("simulate --texture procedural --out '" + out.string() +
                             "' --frames 4 --fps 20 --readout 0.04 --width 160 --height 120 "
                             "--fx 125 --preset fast --seed 5 --write-depth");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("rendered 4/4"), std::string::npos) << r.err;  // plain progress, no tty

  // The same motion computed in-process.
  sim::SceneOptions so;
  so.seed = 5;
  const sim::Scene scene = sim::Scene::Build(so);
  sim::MotionOptions mo;
  mo.preset = sim::MotionPreset::kFast;
  mo.seed = 5;
  mo.duration_s = 3 * 0.05 + 0.04;
  const sim::ContinuousTrajectory traj = sim::MakeTrajectory(mo, scene);

  for (const char* kind : {"gs", "rs"}) {
    const fs::path d = out / kind;
    const auto times = DataLines(d / "times.txt");
    ASSERT_EQ(times.size(), 4u) << kind;
    const auto gt = DataLines(d / "groundtruth.txt");
    ASSERT_EQ(gt.size(), 4u) << kind;
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(times[k][0], std::to_string(k));
      const double t = std::stod(times[k][1]);
      EXPECT_NEAR(t, k * 0.05, 1e-9);
      ASSERT_EQ(gt[k].size(), 8u);
      EXPECT_NEAR(std::stod(gt[k][0]), t, 1e-9);
      // TUM order: t tx ty tz qx qy qz qw, camera-to-world.
      const SE3 T = traj.T_w_c(t);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::stod(gt[k][1 + i]), T.translation()[i], 2e-9);
      const Eigen::Quaterniond q(std::stod(gt[k][7]), std::stod(gt[k][4]), std::stod(gt[k][5]),
                                 std::stod(gt[k][6]));
      EXPECT_LT(q.angularDistance(T.so3().quaternion()), 1e-8);
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", k);
      const LoadedImage img = LoadImageGrey((d / "images" / name).string());
      EXPECT_EQ(img.grey.width(), 160);
      EXPECT_EQ(img.grey.height(), 120);
      EXPECT_EQ(img.bit_depth, 8);
      const LoadedImage depth = LoadImageGrey((d / "depth" / name).string());
      EXPECT_EQ(depth.bit_depth, 16);
    }
    // Dense ground truth: every millisecond over the whole motion.
    const auto dense = DataLines(d / "groundtruth_dense.txt");
    ASSERT_EQ(dense.size(), 191u);
    EXPECT_NEAR(std::stod(dense[123][0]), 0.123, 1e-9);
    EXPECT_NEAR(std::stod(dense[123][1]), traj.T_w_c(0.123).translation().x(), 2e-9);

    const std::string yaml = ReadAll(d / "camera.yaml");
    EXPECT_NE(yaml.find("# rsslam camera calibration\ncamera:\n  model: pinhole\n  width: 160\n"
                        "  height: 120\n  intrinsics: [125, 125, 79.5, 59.5]"),
              std::string::npos)
        << yaml;
    const bool has_rs =
        yaml.find(
            "rolling_shutter:\n  readout_time_s: 0.04\n"
            "  inter_frame_delay_s: 0.01\n  row_order: top_to_bottom\n") != std::string::npos;
    EXPECT_EQ(has_rs, std::string(kind) == "rs") << yaml;
  }

  // The written global-shutter frame and depth are the library's rendering (rounded to 8 and
  // 16 bits); the rolling-shutter frame's first row is exposed at the same time.
  PinholeCamera cam;
  cam.width = 160;
  cam.height = 120;
  cam.fx = cam.fy = 125;
  cam.cx = 79.5;
  cam.cy = 59.5;
  const sim::Renderer renderer(scene, cam, sim::RenderOptions{});
  const sim::RenderedFrame f = renderer.RenderGlobalShutter(traj.T_w_c(0.1));
  const LoadedImage gs = LoadImageGrey((out / "gs" / "images" / "000002.png").string());
  const LoadedImage rs = LoadImageGrey((out / "rs" / "images" / "000002.png").string());
  const LoadedImage depth = LoadImageGrey((out / "gs" / "depth" / "000002.png").string());
  int differing_first_row = 0;
  double rs_gs_last_row = 0;
  for (int y = 0; y < 120; ++y) {
    for (int x = 0; x < 160; ++x) {
      ASSERT_EQ(gs.grey(x, y), std::round(f.image(x, y)));
      const double z = depth.grey(x, y) * 65535.0 / 255.0 / 5000.0;
      ASSERT_NEAR(z, f.depth(x, y), 0.6 / 5000.0);
      if (y == 0) differing_first_row += gs.grey(x, 0) != rs.grey(x, 0);
      if (y == 119) rs_gs_last_row += std::abs(gs.grey(x, y) - rs.grey(x, y));
    }
  }
  EXPECT_LE(differing_first_row, 5);
  EXPECT_GT(rs_gs_last_row / 160, 2.0);  // the fast motion moved the last row
}

std::string FileBytes(const fs::path& p) { return ReadAll(p); }

TEST(SimulateOutput, SameSeedSameBytesDifferentSeedDifferentImages) {
  const auto dir = ScratchDir("simulate_seed");
  auto run = [&](const std::string& name, int seed) {
    const CliResult r =
        RunCli("simulate --texture procedural --quiet --frames 2 --width 96 --height 72 --fx 75 --noise 2 --seed " +
               std::to_string(seed) + " --out '" + (dir / name).string() + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
  };
  run("a", 3);
  run("b", 3);
  run("c", 4);
  for (const char* f : {"gs/images/000001.png", "rs/images/000001.png", "rs/groundtruth.txt"}) {
    EXPECT_EQ(FileBytes(dir / "a" / f), FileBytes(dir / "b" / f)) << f;
    EXPECT_NE(FileBytes(dir / "a" / f), FileBytes(dir / "c" / f)) << f;
  }
}

}  // namespace
}  // namespace rsslam::testing
