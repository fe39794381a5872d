// Semi-dense depth at the simulator's own resolution (640×480, `rsslam simulate`'s default) on its
// slow preset with exact poses: the depth issue's targets, asserted as stated (LABELS e2e: too
// slow for the sanitizer build; depth_test.cc keeps the same checks at 320×240 as unit tests).
//
// Each TEST runs in its own process and renders only the views it uses.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "rsslam/testing/depth_util.h"
#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/init.h"
#include "rsslam/depth/propagate.h"

namespace rsslam::depth {
namespace {

using testing::Accuracy;
using testing::Evaluate;
using testing::TestSequence;

constexpr int kW = 640, kH = 480;

void Print(const char* what, const Accuracy& a) {
  std::printf(
      "640x480 %s: coverage %.3f (%d/%d), valid %d, median %.4f, p95 %.4f, std(e/s) %.3f, "
      "robust std %.3f, beyond 5 sigma %.4f\n",
      what, a.coverage, a.estimated, a.candidates, a.valid, a.median_rel, a.p95_rel,
      a.std_normalised, a.robust_std_normalised, a.frac_beyond_5_sigma);
}

// The noise model of exact poses and noise-free rendering (see depth_test.cc); sub-pixel matches
// are finer than at 320×240 (smoother images per pixel).
DepthOptions ExactPoseOptions() {
  DepthOptions o;
  o.stereo.noise.sigma_line_px = 0.05f;
  o.stereo.noise.sigma_intensity = 1.0f;
  o.stereo.noise.var_subpixel_px2 = 0.005f;
  return o;
}

class DepthFullSize : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { seq_ = new TestSequence(kW, kH); }
  static void TearDownTestSuite() {
    delete seq_;
    seq_ = nullptr;
  }
  // Keyframe 0 mapped from frames 1..n (rendered one at a time, not kept).
  static Keyframe MapFrames(const Keyframe& start, int n, const DepthOptions& o) {
    Keyframe kf = start;
    for (int k = 1; k <= n; ++k) UpdateDepth(seq_->View(k).frame, seq_->T_b_a(k, 0), o, &kf);
    return kf;
  }
  static Keyframe EmptyKeyframe(const testing::RenderedView& v0) {
    Keyframe kf;
    kf.frame = v0.frame;
    kf.depth.Reset(kW, kH);
    return kf;
  }
  static Accuracy Eval(const Keyframe& kf, const ImageF& z_depth, double scale = 1.0) {
    return Evaluate(kf, z_depth, scale * seq_->unit_m(), ExactPoseOptions().stereo.min_gradient);
  }
  static TestSequence* seq_;
};
TestSequence* DepthFullSize::seq_ = nullptr;

// 30 frames: coverage ≥ 60 % of the candidates (|∇I| ≥ min_gradient), median relative
// inverse-depth error < 3 %, 95th percentile < 15 %, honest variance; then the propagation to a
// new keyframe keeps the median within 1.5× of the old one's.
TEST_F(DepthFullSize, ThirtyFramesMeetTheTargetsAndPropagationKeepsThem) {
  const testing::RenderedView v0 = seq_->View(0);
  const DepthOptions o = ExactPoseOptions();
  const Keyframe kf = MapFrames(EmptyKeyframe(v0), 30, o);
  const Accuracy a = Eval(kf, v0.z_depth);
  Print("30 frames", a);
  EXPECT_GE(a.coverage, 0.60);
  EXPECT_LT(a.median_rel, 0.03);
  EXPECT_LT(a.p95_rel, 0.15);
  // Variance honesty: the spread of error / predicted σ. Measured robustly (1.4826 × MAD) since a
  // few gross outliers at occlusion edges would dominate a plain standard deviation; those are
  // bounded separately (fewer than 5 % beyond 5 σ).
  EXPECT_GE(a.robust_std_normalised, 0.5);
  EXPECT_LE(a.robust_std_normalised, 2.0);
  EXPECT_LT(a.frac_beyond_5_sigma, 0.05);

  const testing::RenderedView v30 = seq_->View(30);
  Keyframe next;
  next.frame = v30.frame;
  const float s = MakeKeyframeDepth(kf, seq_->T_b_a(30, 0), o, &next);
  // The new map is in its own normalised units: the ground truth scales by s as well.
  const Accuracy b = Eval(next, v30.z_depth, s);
  Print("propagated", b);
  EXPECT_GT(b.valid, a.valid / 3);
  EXPECT_LT(b.median_rel, 1.5 * a.median_rel);
}

// LSD-SLAM's start: random inverse depth in [0.5, 1.5] (the normalised truth has mean 1); with
// exact poses it converges to a median error below 5 % within 60 frames.
TEST_F(DepthFullSize, RandomInitialisationConvergesInSixtyFrames) {
  const testing::RenderedView v0 = seq_->View(0);
  const DepthOptions o = ExactPoseOptions();
  Keyframe kf = EmptyKeyframe(v0);
  InitRandomDepth(42, o.init, o.stereo.min_gradient, &kf);
  const Accuracy start = Eval(kf, v0.z_depth);
  const Accuracy a = Eval(MapFrames(kf, 60, o), v0.z_depth);
  Print("random init, start", start);
  Print("random init, 60 frames", a);
  EXPECT_GT(start.median_rel, 0.15);  // the start is far from the truth
  EXPECT_LT(a.median_rel, 0.05);
  EXPECT_GT(a.coverage, 0.5);
}

}  // namespace
}  // namespace rsslam::depth
