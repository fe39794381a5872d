// The row cameras of a raw rolling-shutter keyframe (keyframe_rows.h): back-projection from a
// pixel's row camera (R2) and the row-time fixed-point projection (R3) invert each other; with
// the row time dropped (every row at the first row's pose) they do not.
#include "rsslam/map/keyframe_rows.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace rsslam {
namespace {

RollingShutterTiming Readout(double t_r, RowOrder order) {
  RollingShutterTiming t;
  t.readout_s = t_r;
  t.row_order = order;
  return t;
}

// The fast preset's rates: 1.5 m/s (the scene ~2 units away) and 200°/s.
KeyframeRowMotion FastMotion(RowOrder order) {
  KeyframeRowMotion m;
  m.velocity << 0.9, -0.6, 0.9, 1.2, 2.9, -1.5;
  m.timing = Readout(0.03, order);
  return m;
}

TEST(KeyframeRowsTest, BackProjectionAndRowTimeProjectionRoundTrip) {
  const PinholeCamera cam0 = PinholeCamera::Centred(640, 480, 500.0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const RowOrder order : {RowOrder::kTopToBottom, RowOrder::kBottomToTop}) {
    const KeyframeRowMotion motion = FastMotion(order);
    ASSERT_TRUE(motion.moving());
    for (const int level : {0, 2}) {
      const PinholeCamera cam = cam0.AtLevel(level);
      const KeyframeRows rows(motion, cam0, cam);
      // Row 0 of the level is exposed first (top to bottom), its last row nearly t_r later.
      const double tau_top = rows.TauOfRow(0), tau_bottom = rows.TauOfRow(cam.height - 1);
      EXPECT_NEAR(std::abs(tau_bottom - tau_top), 0.03 * (cam.height - 1) / cam.height, 1e-12);
      double max_err = 0, max_err_idepth = 0, sum_zeroed = 0, max_zeroed = 0;
      const int n = 400;
      for (int k = 0; k < n; ++k) {
        const int x = static_cast<int>(unit(rng) * (cam.width - 1));
        const int y = static_cast<int>(unit(rng) * (cam.height - 1));
        const double idepth = 0.3 + 1.5 * unit(rng);
        const Vec3 p = rows.BackProject(x, y, idepth);  // R2
        // The row camera of row y sees p on pixel (x, y) at depth 1 / idepth.
        const Vec3 q = rows.RowPose(y).Inverse() * p;
        EXPECT_NEAR(q.z(), 1.0 / idepth, 1e-9);
        const KeyframeRows::Projection pr = rows.Project(p, 8);  // R3
        ASSERT_TRUE(pr.in_front);
        max_err = std::max(max_err, std::hypot(pr.u - x, pr.v - y));
        max_err_idepth = std::max(max_err_idepth, std::abs(pr.idepth - idepth) / idepth);
        // Without the row time: the first row's camera alone.
        const double u0 = cam.fx * p.x() / p.z() + cam.cx, v0 = cam.fy * p.y() / p.z() + cam.cy;
        const double e0 = std::hypot(u0 - x, v0 - y);
        sum_zeroed += e0;
        max_zeroed = std::max(max_zeroed, e0);
      }
      // The fixed point lands on the pixel (the contraction is ≈ 0.1 per step at these rates;
      // eight steps are far below a millipixel; the row pose is the integer row's).
      EXPECT_LT(max_err, 1e-3) << "level " << level;
      EXPECT_LT(max_err_idepth, 1e-6) << "level " << level;
      // With every row at the first row's pose the points miss their pixels by up to ~10 px
      // (200°/s over 30 ms at f = 500) at level 0.
      const double scale = 1.0 / (1 << level);
      EXPECT_GT(max_zeroed, 5.0 * scale) << "level " << level;
      EXPECT_GT(sum_zeroed / n, 1.5 * scale) << "level " << level;
    }
  }
}

// A keyframe without velocity, or of a global-shutter camera: the pinhole model exactly.
TEST(KeyframeRowsTest, WithoutMotionItIsThePinholeModel) {
  const PinholeCamera cam = PinholeCamera::Centred(320, 240, 250.0);
  KeyframeRowMotion still;
  still.timing = Readout(0.03, RowOrder::kTopToBottom);
  KeyframeRowMotion global = FastMotion(RowOrder::kTopToBottom);
  global.timing.readout_s = 0.0;
  for (const KeyframeRowMotion& m : {still, global}) {
    EXPECT_FALSE(m.moving());
    const KeyframeRows rows(m, cam, cam);
    const Vec3 p = rows.BackProject(100, 70, 0.5);
    const Vec3 expected((100 - cam.cx) / cam.fx * 2.0, (70 - cam.cy) / cam.fy * 2.0, 2.0);
    EXPECT_EQ(p, expected);
    const KeyframeRows::Projection pr = rows.Project(p);
    EXPECT_DOUBLE_EQ(pr.u, cam.fx * p.x() / p.z() + cam.cx);
    EXPECT_DOUBLE_EQ(pr.idepth, 0.5);
  }
}

}  // namespace
}  // namespace rsslam
