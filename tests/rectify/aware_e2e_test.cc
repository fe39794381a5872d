// `rsslam run --rolling-shutter aware` end to end through the CLI: a short slow hand-held
// rolling-shutter sequence at quarter VGA, against the ground truth and against plain tracking
// of the same frames and of the global-shutter twin sequence.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "rsslam/io/trajectory_io.h"
#include "support/cli.h"
#include "support/test_paths.h"
#include "support/trajectory_eval.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using testing::ReadJson;
using testing::RunCli;

struct ModeRun {
  double ate_m = 0;
  int64_t frames = 0, lost = 0;
  nlohmann::json summary;
};

ModeRun RunMode(const fs::path& seq, const fs::path& out, const std::string& mode,
                const std::string& extra = "") {
  std::string log;
  EXPECT_EQ(RunCli("run --dataset " + seq.string() + " --out " + out.string() +
                       " --seed 0 --quiet --rolling-shutter " + mode + " " + extra,
                   &log),
            0)
      << log;
  ModeRun r;
  r.summary = ReadJson(out / "summary.json");
  r.frames = r.summary["frames"];
  r.lost = r.summary["lost"];
  const auto gt = ReadTumTrajectory((seq / "groundtruth.txt").string());
  const auto est = ReadTumTrajectory((out / "trajectory.txt").string());
  r.ate_m = testing::AteByTime(gt.poses, est.poses).ate_m.rmse;
  return r;
}

// Slow preset, 100 frames (3.3 s), 320×240, 30 ms readout. Measured (run seed 0, ATE m, no
// frame lost in any): GS off 0.0062, RS off 0.0185, RS aware 0.0089 (before the two-pass
// bootstrap: GS off 0.0048, RS off 0.0176, RS rectify 0.0098, RS aware 0.0101).
TEST(AwareE2E, SlowRollingShutterTracksEveryFrameCloserToGlobalShutterThanOff) {
  const fs::path dir = testing::ScratchDir("aware_e2e_slow");
  std::string log;
  ASSERT_EQ(RunCli("simulate --texture procedural --preset slow --frames 100 --seed 1 --width 320 "
                   "--height 240 "
                   "--fx 250 --quiet --out " +
                       (dir / "seq").string(),
                   &log),
            0)
      << log;
  const ModeRun gs = RunMode(dir / "seq" / "gs", dir / "gs_off", "off");
  const ModeRun off = RunMode(dir / "seq" / "rs", dir / "rs_off", "off");
  const ModeRun aware = RunMode(dir / "seq" / "rs", dir / "rs_aware", "aware");
  std::printf("ATE m: GS off %.4f  RS off %.4f  RS aware %.4f (lost %lld)\n", gs.ate_m, off.ate_m,
              aware.ate_m, static_cast<long long>(aware.lost));
  EXPECT_EQ(aware.frames, 100);
  EXPECT_EQ(aware.lost, 0);
  EXPECT_EQ(aware.summary["options"]["rolling_shutter"]["mode"], "aware");
  EXPECT_GT(aware.summary["options"]["rolling_shutter"]["aware"]["tracker"]["motion_prior_weight_w"]
                .get<double>(),
            0);
  // The rolling shutter costs plain tracking ~3.7× the global-shutter error here; the aware mode
  // must remove a good part of it.
  EXPECT_GT(off.ate_m, 2.0 * gs.ate_m);  // the sequence shows the effect
  EXPECT_LT(aware.ate_m, 0.8 * off.ate_m);
  EXPECT_LT(aware.ate_m, 3.5 * gs.ate_m);

  // The raw frame's depth update (depth/row_stereo.h) with the threaded runner: the raw frame
  // and its tracked motion reach the mapping thread. Tracking waits for mapping (lag 0) so that
  // the result does not hang on the machine's load (with lag 1, one run under load gave 0.0202 m
  // against 0.0185 for plain tracking); it is held to beating plain tracking rather than to the
  // synchronous margin.
  const fs::path config = dir / "lockstep.yaml";
  { std::ofstream(config) << "runner:\n  max_mapping_lag_frames: 0\n"; }
  const ModeRun threaded = RunMode(dir / "seq" / "rs", dir / "rs_aware_threaded", "aware",
                                   "--runner threaded --config " + config.string());
  std::printf("RS aware threaded: ATE %.4f m (lost %lld)\n", threaded.ate_m,
              static_cast<long long>(threaded.lost));
  EXPECT_EQ(threaded.summary["options"]["runner"]["mode"], "threaded");
  EXPECT_EQ(threaded.frames, 100);
  EXPECT_EQ(threaded.lost, 0);
  EXPECT_LT(threaded.ate_m, off.ate_m);
  EXPECT_LT(threaded.ate_m, 3.5 * gs.ate_m);
}

}  // namespace
}  // namespace rsslam
