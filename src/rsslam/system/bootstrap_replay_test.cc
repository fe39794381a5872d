// The two-pass bootstrap on simulated frames: the probe's depth carried back into the first
// frame agrees with the scene's true depth there, and a run started from it tracks the first
// frames closer to the ground truth than a run started from the random depth.
#include "rsslam/system/bootstrap_replay.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <utility>
#include <vector>

#include "rsslam/eval/evaluate.h"
#include "rsslam/sim/sim.h"
#include "rsslam/testing/system_sequence.h"
#include "rsslam/util/error.h"

namespace rsslam::system {
namespace {

using testing::TestSequence;

// Global-shutter frames of the slow preset at 320×240.
const TestSequence& Frames() {
  static const TestSequence seq = testing::RenderTestSequence(sim::MotionPreset::kSlow, 60);
  return seq;
}

SystemOptions Options() {
  SystemOptions o;
  o.camera = Frames().camera;
  o.seed = 1;
  return o;
}

struct ProbeResult {
  System::CarriedDepth carried;
  int frames = 0;
  bool has_value = false;
};

// The probe over the sequence with the default options (run once, shared by the tests).
const ProbeResult& Probe() {
  static const ProbeResult result = [] {
    const TestSequence& seq = Frames();
    BootstrapProbe probe(Options());
    size_t k = 0;
    while (k < seq.images.size() && probe.Feed(k, seq.t_s[k], seq.images[k])) ++k;
    ProbeResult r;
    r.frames = probe.frames();
    std::optional<System::CarriedDepth> carried = probe.Result();
    r.has_value = carried.has_value();
    if (carried) r.carried = std::move(*carried);
    return r;
  }();
  return result;
}

// Median relative error of the inverse depth against the truth, after the one scale that
// monocular depth leaves free (the median ratio).
double MedianRelativeError(const DepthMap& d, const ImageF& z_m, int* compared) {
  std::vector<double> ratio;
  for (int y = 0; y < d.height; ++y) {
    for (int x = 0; x < d.width; ++x) {
      const int i = d.index(x, y);
      if (d.valid[i] && z_m(x, y) > 0 && d.idepth[i] > 0) ratio.push_back(d.idepth[i] * z_m(x, y));
    }
  }
  *compared = static_cast<int>(ratio.size());
  if (ratio.empty()) return 1.0;
  std::vector<double> sorted = ratio;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double scale = sorted[sorted.size() / 2];
  for (double& r : ratio) r = std::abs(r / scale - 1.0);
  std::nth_element(ratio.begin(), ratio.begin() + ratio.size() / 2, ratio.end());
  return ratio[ratio.size() / 2];
}

// The first `n` frames' poses against the truth (Sim(3)-aligned).
double AteOfFirstFrames(const Trajectory& est, int n) {
  const Trajectory& gt = Frames().ground_truth;
  return eval::AteRmseM(Trajectory(gt.begin(), gt.begin() + n),
                        Trajectory(est.begin(), est.begin() + std::min<size_t>(n, est.size())));
}

Trajectory RunFrom(const SystemOptions& options, const DepthMap* seed) {
  const TestSequence& seq = Frames();
  System slam(options);
  if (seed) slam.SetInitialDepth(*seed);
  for (size_t k = 0; k < seq.images.size(); ++k) slam.Feed(k, seq.t_s[k], seq.images[k]);
  slam.Finish();
  EXPECT_EQ(slam.stats().lost, 0);
  return slam.FrameTrajectory();
}

TEST(BootstrapReplay, CarriedDepthMatchesTheFirstFramesTrueDepth) {
  const TestSequence& seq = Frames();
  ASSERT_TRUE(Probe().has_value);
  const System::CarriedDepth& carried = Probe().carried;
  const int frames = Probe().frames;
  int compared = 0;
  const double error = MedianRelativeError(carried.depth, seq.first_z_m, &compared);
  std::printf("probe %d frames, from keyframe %d, coverage %.3f, %d estimates, median error %.4f\n",
              frames, carried.from_keyframe, carried.coverage, compared, error);
  EXPECT_GE(carried.from_keyframe, 1);  // carried back from a later keyframe
  EXPECT_GE(carried.coverage, Options().bootstrap.replay_min_coverage);
  EXPECT_GT(compared, 2000);
  EXPECT_LT(error, 0.05);
}

TEST(BootstrapReplay, RunFromTheCarriedDepthTracksTheFirstFramesCloserToTheTruth) {
  ASSERT_TRUE(Probe().has_value);
  const System::CarriedDepth& carried = Probe().carried;
  const Trajectory random_start = RunFrom(Options(), nullptr);
  const Trajectory seeded_start = RunFrom(Options(), &carried.depth);
  const double ate_random = AteOfFirstFrames(random_start, 30);
  const double ate_seeded = AteOfFirstFrames(seeded_start, 30);
  std::printf("first 30 frames: ATE %.4f m from the random depth, %.4f m from the probe's\n",
              ate_random, ate_seeded);
  EXPECT_LT(ate_seeded, 0.7 * ate_random);
}

TEST(BootstrapReplay, NothingBeforeTheFirstFrameAndADepthOfAnotherSizeIsRefused) {
  System slam(Options());
  EXPECT_FALSE(slam.DepthInFirstKeyframe(0.5).has_value());
  DepthMap wrong;
  wrong.Reset(100, 80);
  EXPECT_THROW(slam.SetInitialDepth(wrong), InputError);
  SystemOptions off = Options();
  off.bootstrap.replay_max_keyframes = 0;
  EXPECT_THROW(off.Check(), InputError);
}

}  // namespace
}  // namespace rsslam::system
