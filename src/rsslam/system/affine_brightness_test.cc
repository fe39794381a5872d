// Affine brightness (SE3Tracker::Options::estimate_affine) through the whole system on simulated
// frames whose exposure falls steadily, as an auto-exposure camera's does when the scene brightens:
// tracking estimates each frame's brightness against its keyframe, a new keyframe keeps its
// brightness against its parent, and the depth update compares intensities in the frame's
// brightness (depth::StereoBrightness).
#include <gtest/gtest.h>

#include <cstdio>
#include <utility>
#include <vector>

#include "rsslam/eval/evaluate.h"
#include "rsslam/sim/sim.h"
#include "rsslam/system/system.h"
#include "rsslam/testing/system_sequence.h"

namespace rsslam::system {
namespace {

using testing::TestSequence;

constexpr int kFrames = 90;

// The slow preset's frames (testing/system_sequence.h); the gain falls linearly from 1 to
// `final_gain` over the sequence.
TestSequence Frames(double final_gain) {
  return testing::RenderTestSequence(sim::MotionPreset::kSlow, kFrames, [final_gain](int k) {
    return 1.0 + (final_gain - 1.0) * k / (kFrames - 1);
  });
}

struct RunResult {
  double ate_m = 0;
  int64_t lost = 0;
  int64_t depth_updates = 0;
};

RunResult RunSystem(const TestSequence& seq, bool estimate_affine) {
  SystemOptions o;
  o.camera = seq.camera;
  o.seed = 1;
  o.tracking.tracker.estimate_affine = estimate_affine;
  System slam(o);
  for (size_t k = 0; k < seq.images.size(); ++k) slam.Feed(k, seq.t_s[k], seq.images[k]);
  slam.Finish();
  RunResult r;
  r.ate_m = eval::AteRmseM(seq.ground_truth, slam.FrameTrajectory());
  r.lost = slam.stats().lost;
  r.depth_updates = slam.stats().depth_updates;
  return r;
}

TEST(AffineBrightness, ComposeAndInverseChainFrameKeyframeAndParent) {
  const AffineBrightness f_kf{0.8, 5.0}, kf_parent{1.25, -10.0};
  const AffineBrightness f_parent = Compose(f_kf, kf_parent);
  const double i_parent = 97.0;
  const double i_kf = kf_parent.a * i_parent + kf_parent.b;
  EXPECT_NEAR(f_parent.a * i_parent + f_parent.b, f_kf.a * i_kf + f_kf.b, 1e-12);
  const AffineBrightness identity = Compose(f_kf, Inverse(f_kf));
  EXPECT_NEAR(identity.a, 1.0, 1e-12);
  EXPECT_NEAR(identity.b, 0.0, 1e-12);
}

// The exposure falls to 60 % over 3 s. With the affine pair the run keeps every frame and stays
// within a few times the accuracy at constant exposure; without it tracking has no model of the
// change (the run loses frames, and relocalising onto an older keyframe once made an odometry
// edge whose information was indefinite: the pose graph's check then ended the run).
TEST(AffineBrightness, FallingExposureIsTrackedAndMapped) {
  const RunResult constant = RunSystem(Frames(1.0), /*estimate_affine=*/true);
  const TestSequence falling = Frames(0.6);
  const RunResult with = RunSystem(falling, /*estimate_affine=*/true);
  const RunResult without = RunSystem(falling, /*estimate_affine=*/false);
  std::printf(
      "ATE m / lost / depth updates: constant exposure %.4f / %lld / %lld, falling with affine "
      "%.4f / %lld / %lld, without %.4f / %lld / %lld\n",
      constant.ate_m, static_cast<long long>(constant.lost),
      static_cast<long long>(constant.depth_updates), with.ate_m, static_cast<long long>(with.lost),
      static_cast<long long>(with.depth_updates), without.ate_m,
      static_cast<long long>(without.lost), static_cast<long long>(without.depth_updates));
  EXPECT_EQ(with.lost, 0);
  EXPECT_LT(with.ate_m, 3.0 * constant.ate_m);
  EXPECT_LT(with.ate_m, 0.3 * without.ate_m);
}

}  // namespace
}  // namespace rsslam::system
