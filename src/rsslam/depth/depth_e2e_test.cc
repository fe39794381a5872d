// Full-size (640×480) mapping with exact poses on the simulator's slow preset (LABELS e2e).
#include <gtest/gtest.h>

#include <cstdio>

#include "rsslam/depth/depth_test_util.h"
#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/propagate.h"

namespace rsslam::depth {
namespace {

TEST(DepthMappingFullSize, ThirtyFramesThenPropagation) {
  const testing::TestSequence seq(640, 480);
  DepthOptions o;  // the noise model of exact poses and noise-free rendering
  o.stereo.sigma_line_px = 0.05f;
  o.stereo.sigma_intensity = 1.0f;
  o.stereo.var_subpixel_px2 = 0.005f;  // smoother per pixel than at 320x240: finer matches
  const testing::RenderedView v0 = seq.View(0);
  Keyframe kf;
  kf.frame = v0.frame;
  kf.depth.Reset(640, 480);
  for (int k = 1; k <= 30; ++k) UpdateDepth(seq.View(k).frame, seq.T_b_a(k, 0), o, &kf);
  const testing::Accuracy a =
      testing::Evaluate(kf, v0.z_depth, seq.unit_m(), o.stereo.min_gradient);
  std::printf("640x480, 30 frames: coverage %.3f median %.4f p95 %.4f robust std(e/s) %.3f\n",
              a.coverage, a.median_rel, a.p95_rel, a.robust_std_normalised);
  EXPECT_GE(a.coverage, 0.60);
  EXPECT_LT(a.median_rel, 0.03);
  EXPECT_LT(a.p95_rel, 0.15);
  EXPECT_GE(a.robust_std_normalised, 0.5);
  EXPECT_LE(a.robust_std_normalised, 2.0);

  const testing::RenderedView v30 = seq.View(30);
  Keyframe next;
  next.frame = v30.frame;
  const float s = MakeKeyframeDepth(kf, seq.T_b_a(30, 0), o, &next);
  const testing::Accuracy b =
      testing::Evaluate(next, v30.z_depth, s * seq.unit_m(), o.stereo.min_gradient);
  std::printf("640x480, propagated: coverage %.3f median %.4f p95 %.4f\n", b.coverage, b.median_rel,
              b.p95_rel);
  EXPECT_LT(b.median_rel, 1.5 * a.median_rel);
}

}  // namespace
}  // namespace rsslam::depth
