// Loop closure end to end: one lap of the simulator's loop preset (the camera returns to its
// start pose), run with and without the Sim(3) constraint search.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "rsslam/eval/evaluate.h"
#include "rsslam/io/trajectory_io.h"
#include "support/cli.h"
#include "support/test_paths.h"
#include "support/trajectory_eval.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;

using testing::CliResult;
using testing::ReadJson;
using testing::RunCli;

struct LoopRun {
  nlohmann::json summary;
  // The end point relative to the start: the last keyframe's position minus the first's (after
  // the final optimisation, rotated and scaled by the Sim(3) alignment to the ground truth),
  // against the same difference of the true positions. Without loop closure this is the drift
  // accumulated over the lap; alignment alone cannot hide it (it does not depend on the
  // alignment's translation).
  double end_error_m = 0;
  double keyframe_ate_m = 0;  // keyframes.txt, after the final optimisation
  double ate_rmse_m = 0;      // every written frame (as tracked, before later corrections)
};

LoopRun RunSlam(const fs::path& seq, const fs::path& out, const std::string& extra) {
  const CliResult run = RunCli("run --dataset " + seq.string() + " --out " + out.string() +
                               " --quiet --seed 1 " + extra);
  EXPECT_EQ(run.exit_code, 0) << run.all();
  LoopRun r;
  r.summary = ReadJson(out / "summary.json");
  const auto gt = ReadTumTrajectory((seq / "groundtruth.txt").string());
  const auto kfs = ReadTumTrajectory((out / "keyframes.txt").string());
  const eval::EvalResult k = testing::AteByTime(gt.poses, kfs.poses);
  EXPECT_GE(k.pairs, 10u);
  // Aligned positions: differences of est_position are the estimate's, rotated and scaled.
  const Vec3 est_gap = k.est_position.back() - k.est_position.front();
  const Vec3 ref_gap = k.ref_position.back() - k.ref_position.front();
  r.end_error_m = (est_gap - ref_gap).norm();
  r.keyframe_ate_m = k.ate_m.rmse;
  const auto est = ReadTumTrajectory((out / "trajectory.txt").string());
  r.ate_rmse_m = testing::AteByTime(gt.poses, est.poses).ate_m.rmse;
  return r;
}

// One lap in 10 s at a small image size (keeps each test well under a minute and a half).
fs::path SimulateLap(const fs::path& dir) {
  const CliResult sim = RunCli(
      "simulate --texture procedural --preset loop --duration 10 --speed-scale 2 --width 320 --height 240 "
      "--fx 250 --seed 3 --quiet --out " +
      (dir / "loop").string());
  EXPECT_EQ(sim.exit_code, 0) << sim.all();
  return dir / "loop" / "gs";
}

TEST(LoopClosureE2E, LoopPresetClosesTheLoopAndHalvesTheEndPointError) {
  const fs::path dir = testing::ScratchDir("loop_closure_e2e");
  const fs::path seq = SimulateLap(dir);
  const LoopRun with = RunSlam(seq, dir / "with", "");
  const LoopRun without = RunSlam(seq, dir / "without", "--no-loop-closure");
  for (const auto* r : {&with, &without}) {
    std::printf(
        "%s: %d loop constraints, end error %.4f m, keyframe ATE %.4f m, frame ATE %.4f m\n",
        r == &with ? "with loop closure" : "without          ",
        r->summary["loop_constraints"].get<int>(), r->end_error_m, r->keyframe_ate_m,
        r->ate_rmse_m);
  }
  EXPECT_EQ(with.summary["lost"].get<int>(), 0);
  EXPECT_GE(with.summary["loop_constraints"].get<int>(), 1);
  EXPECT_EQ(without.summary["loop_constraints"].get<int>(), 0);
  EXPECT_FALSE(without.summary["options"]["loop"]["enabled"].get<bool>());
  EXPECT_LE(with.end_error_m, 0.5 * without.end_error_m);
}

// The lap's 29 keyframes with a solve that moves only the newest 8: the loop constraints back
// to the first keyframes disagree with the held part, so the whole graph is solved then, and
// the map comes out as with whole solves throughout. (Without that trigger the run makes one
// whole solve fewer: only the final one would close the loop.)
TEST(LoopClosureE2E, WithOnlyTheNewestKeyframesMovedTheLoopStillClosesTheWholeMap) {
  const fs::path dir = testing::ScratchDir("loop_closure_active_e2e");
  const fs::path seq = SimulateLap(dir);
  const auto config = [&](int active) {
    const fs::path file = dir / ("active" + std::to_string(active) + ".yaml");
    std::ofstream(file) << "loop:\n  active_keyframes: " << active << "\n";
    return " --config " + file.string();
  };
  const LoopRun whole = RunSlam(seq, dir / "whole", config(0));
  const LoopRun newest = RunSlam(seq, dir / "newest", config(8));
  const LoopRun without = RunSlam(seq, dir / "without", "--no-loop-closure");
  const int solves = newest.summary["graph_optimisations"].get<int>();
  const int whole_solves = newest.summary["graph_whole_solves"].get<int>();
  std::printf("newest 8: %d solves, %d of the whole graph; keyframe ATE %.4f m (whole: %.4f m)\n",
              solves, whole_solves, newest.keyframe_ate_m, whole.keyframe_ate_m);
  EXPECT_EQ(whole.summary["graph_whole_solves"].get<int>(),
            whole.summary["graph_optimisations"].get<int>());
  EXPECT_GE(newest.summary["loop_constraints"].get<int>(), 1);
  // Whole: the 8 solves while the map fits in the newest 8, at least one after a loop
  // constraint that disagreed, and the final one; the rest hold the older keyframes.
  EXPECT_GE(whole_solves, 8 + 2);
  EXPECT_GE(solves - whole_solves, 10);
  EXPECT_LE(newest.keyframe_ate_m, 1.1 * whole.keyframe_ate_m + 0.001);
  EXPECT_LE(newest.end_error_m, 0.5 * without.end_error_m);
}

}  // namespace
}  // namespace rsslam
