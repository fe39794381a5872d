// The global-shutter twin of a raw rolling-shutter keyframe (global_shutter_keyframe.h) on the
// simulator's room: its image is close to the first-row camera's global-shutter view, and its
// depth is that view's.
#include "rsslam/system/global_shutter_keyframe.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "rsslam/depth/depth_test_util.h"
#include "rsslam/depth/gradient.h"
#include "rsslam/geometry/so3.h"

namespace rsslam::system {
namespace {

constexpr int kW = 320, kH = 240;

TEST(GlobalShutterTwin, RectifiedImageAndDepthOfTheFirstRowCamera) {
  const depth::testing::TestSequence seq(kW, kH);
  RollingShutterTiming timing;
  timing.readout_s = 0.03;
  const Vec3 v_m(0.3, 0.0, 0.05), w(0.1, 0.8, 0.05);  // ~7 px between first and last row
  std::vector<SE3> rows;
  for (int r = 0; r < kH; ++r) {
    const double tau = timing.RowTime(0.0, r, kH);
    rows.push_back(seq.T_w_c(0) * SE3(SO3::Exp(tau * w), tau * v_m));
  }
  const depth::testing::RenderedView raw_view = seq.ViewRows(0, rows);
  const depth::testing::RenderedView gs_view = seq.View(0);
  Keyframe raw;
  raw.frame = raw_view.frame;
  raw.rows.velocity << v_m / seq.unit_m(), w;
  raw.rows.timing = timing;
  raw.depth.Reset(kW, kH);
  for (int y = 2; y < kH - 2; ++y) {
    for (int x = 2; x < kW - 2; ++x) {
      const float z = raw_view.z_depth(x, y);
      if (!(z > 0) || depth::GradientNorm2At(raw_view.frame.image(0), x, y) < 25.0f) continue;
      const int i = raw.depth.index(x, y);
      raw.depth.valid[i] = 1;
      raw.depth.idepth[i] = raw.depth.idepth_smoothed[i] = static_cast<float>(seq.unit_m() / z);
      raw.depth.idepth_var[i] = 1e-4f;
      raw.depth.validity[i] = 20;
    }
  }
  GlobalShutterTwinOptions o;
  o.num_levels = 3;
  const Keyframe twin = GlobalShutterTwin(raw, seq.camera(), o);
  EXPECT_FALSE(twin.rows.moving());
  // Photometric RMS against the global-shutter view, over pixels away from the border fill.
  auto rms = [&](const ImageF& a) {
    double sum = 0;
    int n = 0;
    for (int y = 10; y < kH - 10; ++y) {
      for (int x = 10; x < kW - 10; ++x) {
        const double d = a(x, y) - gs_view.frame.image(0)(x, y);
        if (!std::isfinite(d)) continue;
        sum += d * d;
        ++n;
      }
    }
    return std::sqrt(sum / std::max(1, n));
  };
  const double rms_raw = rms(raw.frame.image(0)), rms_twin = rms(twin.frame.image(0));
  const depth::testing::Accuracy a =
      depth::testing::Evaluate(twin, gs_view.z_depth, seq.unit_m(), 0.0f);
  int raw_valid = 0;
  for (const uint8_t v : raw.depth.valid) raw_valid += v;
  std::printf("RMS to the GS view: raw %.2f, twin %.2f; twin depth %d of %d (median %.5f)\n",
              rms_raw, rms_twin, a.valid, raw_valid, a.median_rel);
  EXPECT_LT(rms_twin, 0.5 * rms_raw);
  EXPECT_GT(a.valid, 0.85 * raw_valid);
  EXPECT_LT(a.median_rel, 0.002);
  // A keyframe without motion is its own twin.
  Keyframe still = raw;
  still.rows = KeyframeRowMotion();
  EXPECT_EQ(GlobalShutterTwin(still, seq.camera(), o).depth.idepth, raw.depth.idepth);
}

}  // namespace
}  // namespace rsslam::system
