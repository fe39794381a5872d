// Depth estimation against the analytic test scene (320×240, exact poses).
#include <gtest/gtest.h>

#include <cstdio>

#include "rsslam/depth/depth_test_util.h"
#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/init.h"
#include "rsslam/depth/keyframe_selection.h"
#include "rsslam/depth/propagate.h"
#include "rsslam/depth/stereo.h"

namespace rsslam::depth {
namespace {

using testing::Accuracy;
using testing::Evaluate;
using testing::TestSequence;

constexpr int kW = 320, kH = 240;

void Print(const char* what, const Accuracy& a) {
  std::printf(
      "%s: coverage %.3f (%d/%d), valid %d, median %.4f, p95 %.4f, std(e/s) %.3f, robust std "
      "%.3f, beyond 5 sigma %.4f, bad %d\n",
      what, a.coverage, a.estimated, a.candidates, a.valid, a.median_rel, a.p95_rel,
      a.std_normalised, a.robust_std_normalised, a.frac_beyond_5_sigma, a.bad);
}

Keyframe MakeKeyframe(const TestSequence& seq, const testing::RenderedView& v0) {
  Keyframe kf;
  kf.frame = v0.frame;
  kf.depth.Reset(seq.camera().width, seq.camera().height);
  return kf;
}

// Maps frames 1..n into keyframe 0 (empty prior); returns the keyframe.
Keyframe MapFrames(const TestSequence& seq, const testing::RenderedView& v0, int n,
                   const DepthOptions& o) {
  Keyframe kf = MakeKeyframe(seq, v0);
  for (int k = 1; k <= n; ++k) UpdateDepth(seq.View(k).frame, seq.T_b_a(k, 0), o, &kf);
  return kf;
}

// The noise model of this test data: exact poses (no epipolar-line error beyond rounding) and
// noise-free rendering (only interpolation error, about 1 grey level).
DepthOptions ExactPoseOptions() {
  DepthOptions o;
  o.stereo.sigma_line_px = 0.05f;
  o.stereo.sigma_intensity = 1.0f;
  return o;
}

class DepthMapping : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    seq_ = new TestSequence(kW, kH);
    v0_ = new testing::RenderedView(seq_->View(0));
    kf30_ = new Keyframe(MapFrames(*seq_, *v0_, 30, ExactPoseOptions()));
  }
  static void TearDownTestSuite() {
    delete kf30_;
    delete v0_;
    delete seq_;
  }
  static TestSequence* seq_;
  static testing::RenderedView* v0_;
  static Keyframe* kf30_;
};
TestSequence* DepthMapping::seq_ = nullptr;
testing::RenderedView* DepthMapping::v0_ = nullptr;
Keyframe* DepthMapping::kf30_ = nullptr;

TEST_F(DepthMapping, ThirtyFramesWithExactPosesAreAccurate) {
  const DepthOptions o;
  const Accuracy a = Evaluate(*kf30_, v0_->z_depth, seq_->unit_m(), o.stereo.min_gradient);
  Print("30 frames", a);
  Print("30 frames (smoothed)",
        Evaluate(*kf30_, v0_->z_depth, seq_->unit_m(), o.stereo.min_gradient, 0.15, true));
  EXPECT_GE(a.coverage, 0.60);
  EXPECT_LT(a.median_rel, 0.03);
  EXPECT_LT(a.p95_rel, 0.15);
}

// The spread of error / σ is measured robustly (MAD): the few gross outliers (occlusion edges)
// would otherwise dominate a plain standard deviation; they are bounded separately.
TEST_F(DepthMapping, VarianceIsHonest) {
  const Accuracy a = Evaluate(*kf30_, v0_->z_depth, seq_->unit_m(), 5.0f);
  EXPECT_GE(a.robust_std_normalised, 0.5);
  EXPECT_LE(a.robust_std_normalised, 2.0);
  EXPECT_LT(a.frac_beyond_5_sigma, 0.05);
}

}  // namespace
}  // namespace rsslam::depth
