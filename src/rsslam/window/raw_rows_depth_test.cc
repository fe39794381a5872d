// DepthInRawRows (raw_rows_depth.h): each estimate moved to where the raw image's row camera sees
// its point, so that read back through the row cameras (R2) it lies on the surface the rectified
// depth describes; without motion nothing moves.
#include "rsslam/window/raw_rows_depth.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rsslam::window {
namespace {

const PinholeCamera kCamera = PinholeCamera::Centred(320, 240, 250);

// A smooth surface in the first-row camera: inverse depth as a function of the rectified pixel.
double SurfaceIdepth(double x, double y) { return 0.5 + 0.15 * std::sin(x / 25.0) + 0.001 * y; }

DepthMap RectifiedDepth() {
  DepthMap d;
  d.Reset(kCamera.width, kCamera.height);
  for (int y = 0; y < d.height; ++y) {
    for (int x = 0; x < d.width; ++x) {
      const int i = d.index(x, y);
      d.idepth[i] = static_cast<float>(SurfaceIdepth(x, y));
      d.idepth_var[i] = 1e-4f;
      d.valid[i] = 1;
    }
  }
  return d;
}

KeyframeRowMotion Motion(const Vec6& velocity) {
  KeyframeRowMotion m;
  m.velocity = velocity;
  m.timing.readout_s = 0.03;
  return m;
}

TEST(DepthInRawRows, WithoutMotionTheEstimatesStayWhereTheyAre) {
  const DepthMap rectified = RectifiedDepth();
  const DepthMap raw =
      DepthInRawRows(rectified, KeyframeRows(Motion(Vec6::Zero()), kCamera, kCamera));
  for (size_t i = 0; i < rectified.size(); ++i) {
    ASSERT_EQ(raw.valid[i], 1) << i;
    ASSERT_FLOAT_EQ(raw.idepth[i], rectified.idepth[i]) << i;
    ASSERT_FLOAT_EQ(raw.idepth_var[i], rectified.idepth_var[i]) << i;
  }
}

TEST(DepthInRawRows, ReadBackThroughTheRowCamerasTheyLieOnTheSurface) {
  Vec6 velocity;
  velocity << 0.3, -0.1, 0.2, 0.4, 1.5, -0.3;  // units/s, rad/s: 2.6° over the readout
  const KeyframeRows rows(Motion(velocity), kCamera, kCamera);
  const DepthMap raw = DepthInRawRows(RectifiedDepth(), rows);
  int checked = 0;
  double largest_shift_px = 0;
  for (int v = 0; v < raw.height; ++v) {
    for (int u = 0; u < raw.width; ++u) {
      const int j = raw.index(u, v);
      if (!raw.valid[j]) continue;
      const Vec3 X = rows.BackProject(u, v, raw.idepth[j]);
      const double x = kCamera.fx * X.x() / X.z() + kCamera.cx;
      const double y = kCamera.fy * X.y() / X.z() + kCamera.cy;
      if (x < 1 || y < 1 || x > kCamera.width - 2 || y > kCamera.height - 2) continue;
      ++checked;
      largest_shift_px = std::max(largest_shift_px, std::hypot(x - u, y - v));
      // The raw pixel is the nearest integer one (half a pixel of the surface's slope at most).
      ASSERT_NEAR(1.0 / X.z(), SurfaceIdepth(x, y), 4e-3) << u << "," << v;
    }
  }
  EXPECT_GT(checked, raw.width * raw.height * 8 / 10);
  EXPECT_GT(largest_shift_px, 3.0);  // the motion moves the bottom rows by several pixels
}

}  // namespace
}  // namespace rsslam::window
