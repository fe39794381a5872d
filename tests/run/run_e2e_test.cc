// The system end to end through the CLI on simulated sequences with exact ground truth.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "rsslam/eval/evaluate.h"
#include "rsslam/io/trajectory_io.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;

int RunCli(const std::string& args, std::string* output = nullptr) {
  const std::string log =
      (fs::path(RSSLAM_TEST_TMP) / ("cli_output_" + std::to_string(getpid()) + ".txt")).string();
  const std::string cmd = testing::CliPath().string() + " " + args + " > " + log + " 2>&1";
  const int status = std::system(cmd.c_str());
  if (output) {
    std::ifstream in(log);
    std::stringstream s;
    s << in.rdbuf();
    *output = s.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

double PathLength(const Trajectory& t) {
  double l = 0;
  for (size_t i = 1; i < t.size(); ++i)
    l += (t[i].T_w_c.translation() - t[i - 1].T_w_c.translation()).norm();
  return l;
}

// ATE after Sim(3) alignment, pairs associated by time (as `rsslam eval` does by default).
eval::EvalResult AteByTime(const Trajectory& gt, const Trajectory& est) {
  eval::TrajectoryInput ref{"gt", gt, {}, true}, e{"est", est, {}, true};
  for (size_t i = 0; i < ref.poses.size(); ++i) ref.frame_index.push_back(i);
  for (size_t i = 0; i < e.poses.size(); ++i) e.frame_index.push_back(i);
  eval::EvalOptions opt;
  opt.compute_rpe = false;
  return eval::Evaluate(ref, e, opt);
}

struct RunMetrics {
  double ate_rmse_m = 0, path_m = 0;
  int64_t lost = 0, frames = 0;
  std::string traj_bytes;
};

RunMetrics RunAndEvaluate(const fs::path& seq, const fs::path& out, const std::string& extra) {
  std::string log;
  const int rc = RunCli(
      "run --dataset " + seq.string() + " --out " + out.string() + " --quiet " + extra, &log);
  EXPECT_EQ(rc, 0) << log;
  RunMetrics m;
  const auto summary = ReadJson(out / "summary.json");
  m.lost = summary["lost"];
  m.frames = summary["frames"];
  const auto gt = ReadTumTrajectory((seq / "groundtruth.txt").string());
  const auto est = ReadTumTrajectory((out / "trajectory.txt").string());
  const eval::EvalResult r = AteByTime(gt.poses, est.poses);
  m.ate_rmse_m = r.ate_m.rmse;
  m.path_m = PathLength(gt.poses);
  std::ifstream in(out / "trajectory.txt");
  std::stringstream s;
  s << in.rdbuf();
  m.traj_bytes = s.str();
  return m;
}

// ctest runs every TEST in its own process, possibly in parallel: each test simulates into a
// scratch folder of its own.
fs::path Simulate(const std::string& name, int frames) {
  const fs::path dir = testing::ScratchDir("run_e2e_" + name);
  std::string log;
  EXPECT_EQ(RunCli("simulate --preset slow --frames " + std::to_string(frames) +
                       " --seed 3 --quiet --out " + (dir / "slow").string(),
                   &log),
            0)
      << log;
  return dir;
}

TEST(RunE2E, SlowGlobalShutterTracksEveryFrameWithSmallAte) {
  const fs::path dir = Simulate("slow_gs", 150);
  const RunMetrics m = RunAndEvaluate(dir / "slow" / "gs", dir / "out_slow", "--seed 1");
  EXPECT_EQ(m.frames, 150);
  EXPECT_EQ(m.lost, 0);
  const double ate_percent = 100.0 * m.ate_rmse_m / m.path_m;
  std::printf("slow GS: ATE %.4f m over %.3f m path = %.3f %%\n", m.ate_rmse_m, m.path_m,
              ate_percent);
  // The target is under 0.5 % of the path (0.1 % is where we want to be); the system reaches
  // 0.42 % on this sequence today (the run is deterministic). The bound catches regressions.
  EXPECT_LT(ate_percent, 0.5);
}

TEST(RunE2E, SameSeedGivesIdenticalTrajectoryBytes) {
  const fs::path dir = Simulate("determinism", 60);
  const RunMetrics a = RunAndEvaluate(dir / "slow" / "gs", dir / "det_a", "--seed 7");
  const RunMetrics b = RunAndEvaluate(dir / "slow" / "gs", dir / "det_b", "--seed 7");
  EXPECT_FALSE(a.traj_bytes.empty());
  EXPECT_EQ(a.traj_bytes, b.traj_bytes);
}

// Real rolling-shutter data (Kinect, TUM fr3_teddy, first 200 frames): the run must reach the
// end without losing track; its accuracy is recorded (time association with the 100 Hz
// motion-capture ground truth, Sim(3) alignment).
TEST(RunE2E, RealTeddySequenceRunsToTheEnd) {
  RSSLAM_REQUIRE_DATA("tum-fr3-teddy-first200");
  const fs::path seq = testing::SharedDataDir() / "tum-fr3-teddy-first200";
  const fs::path out = testing::ScratchDir("run_e2e_teddy");
  std::string log;
  ASSERT_EQ(RunCli("run --dataset " + seq.string() + " --calib " +
                       (testing::SourceDir() / "tests/fixtures/calib/tum3_pinhole.yaml").string() +
                       " --allow-missing-tail --quiet --seed 0 --out " + out.string(),
                   &log),
            0)
      << log;
  const auto summary = ReadJson(out / "summary.json");
  EXPECT_EQ(summary["frames"], 200);
  EXPECT_EQ(summary["lost"], 0) << summary.dump();
  // frames.csv: one row per input frame after the header.
  std::ifstream frames(out / "frames.csv");
  int rows = 0;
  for (std::string line; std::getline(frames, line);) ++rows;
  EXPECT_EQ(rows, 201);

  const auto gt = ReadTumTrajectory((seq / "groundtruth.txt").string());
  const auto est = ReadTumTrajectory((out / "trajectory.txt").string());
  const eval::EvalResult r = AteByTime(gt.poses, est.poses);
  EXPECT_GE(r.pairs, 190u);
  Trajectory gt_span;
  for (const auto& p : gt.poses) {
    if (p.t >= est.poses.front().t && p.t <= est.poses.back().t) gt_span.push_back(p);
  }
  const double ate_percent = 100.0 * r.ate_m.rmse / PathLength(gt_span);
  std::printf("teddy: ATE %.4f m over %.3f m = %.2f %% (%zu pairs)\n", r.ate_m.rmse,
              PathLength(gt_span), ate_percent, r.pairs);
  // 2.4 % today (DSO: 0.29 %); the bound catches regressions, it is not the goal.
  EXPECT_LT(ate_percent, 4.0);
}

// The fast preset (≈1 m/s, a 60° rotation burst within the first 20 frames): the first keyframe
// leaves the view during the bootstrap. Measured: 0 of 150 frames lost, ATE 0.0122 m over
// 4.79 m = 0.26 % (117 frames were lost while keyframes waited for the bootstrap's end).
TEST(RunE2E, FastGlobalShutterTracksEveryFrame) {
  const fs::path dir = testing::ScratchDir("run_e2e_fast_gs");
  std::string log;
  ASSERT_EQ(RunCli("simulate --preset fast --frames 150 --seed 5 --quiet --out " +
                       (dir / "fast").string(),
                   &log),
            0)
      << log;
  const RunMetrics m = RunAndEvaluate(dir / "fast" / "gs", dir / "out", "--seed 0");
  EXPECT_EQ(m.frames, 150);
  EXPECT_EQ(m.lost, 0);
  const double ate_percent = 100.0 * m.ate_rmse_m / m.path_m;
  std::printf("fast GS: ATE %.4f m over %.3f m = %.2f %%\n", m.ate_rmse_m, m.path_m, ate_percent);
  EXPECT_LT(ate_percent, 0.5);
}

// Rectification with the true intra-frame motion (the simulator's 1 kHz ground truth) on the
// fast rolling-shutter sequence: the method itself, without prediction error. Measured on the
// first 60 frames: ATE 0.033 m vs 0.250 m unrectified, no frame lost either way.
TEST(RunE2E, FastRollingShutterRectifiedWithTrueMotionHalvesTheError) {
  const fs::path dir = testing::ScratchDir("run_e2e_fast_rs");
  std::string log;
  ASSERT_EQ(
      RunCli("simulate --preset fast --frames 60 --seed 5 --quiet --out " + (dir / "fast").string(),
             &log),
      0)
      << log;
  const fs::path rs = dir / "fast" / "rs";
  const RunMetrics off = RunAndEvaluate(rs, dir / "off", "--seed 0");
  const RunMetrics rect = RunAndEvaluate(rs, dir / "rect",
                                         "--seed 0 --rolling-shutter rectify --rs-known-motion " +
                                             (rs / "groundtruth_dense.txt").string());
  std::printf("fast RS, 60 frames: ATE off %.4f m, rectified with true motion %.4f m\n",
              off.ate_rmse_m, rect.ate_rmse_m);
  EXPECT_EQ(rect.lost, 0);
  EXPECT_LE(rect.lost, off.lost);
  EXPECT_LT(rect.ate_rmse_m, 0.5 * off.ate_rmse_m);
}

TEST(RunE2E, BadInputGivesAClearErrorAndNonZeroExit) {
  const fs::path dir = testing::ScratchDir("run_e2e_bad_input");
  std::string log;
  EXPECT_NE(RunCli("run --dataset " + (dir / "does_not_exist").string() + " --out " +
                       (dir / "x").string(),
                   &log),
            0);
  EXPECT_NE(log.find("does_not_exist"), std::string::npos) << log;
  EXPECT_NE(RunCli("run --dataset " + dir.string() + " --out " + (dir / "y").string() +
                       " --rolling-shutter sideways",
                   &log),
            0);
  EXPECT_NE(log.find("rolling-shutter"), std::string::npos) << log;
}

}  // namespace
}  // namespace rsslam
