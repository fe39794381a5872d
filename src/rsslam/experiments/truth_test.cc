// The experiments' ground-truth helpers (truth.h): the keyframe's scale against the truth, the
// true depth in that scale, and the true readout velocity in the aware tracker's model.
#include "rsslam/experiments/truth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rsslam/geometry/so3.h"
#include "rsslam/map/keyframe_rows.h"

namespace rsslam::experiments {
namespace {

TEST(Truth, TrueDepthInTheKeyframesScale) {
  constexpr int kW = 40, kH = 30;
  ImageF z(kW, kH);
  DepthMap depth;
  depth.Reset(kW, kH);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> noise(0.8f, 1.25f);  // estimate error factor
  const float s_true = 0.37f;                                // keyframe idepth = s / z
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      z(x, y) = 1.0f + 0.05f * x + 0.02f * y;
      const int i = depth.index(x, y);
      depth.valid[i] = (x + y) % 3 != 0;
      depth.idepth[i] = depth.idepth_smoothed[i] = s_true / z(x, y) * noise(rng);
    }
  }
  z(5, 5) = 0.0f;  // no true depth: that estimate is dropped
  const int i55 = depth.index(5, 5);
  depth.valid[i55] = 1;
  const float s = TrueDepthScale(depth, z);
  // The median of a factor symmetric in log around 1 (0.8 .. 1.25): about s_true.
  EXPECT_NEAR(s, s_true, 0.03f * s_true);
  ReplaceWithTrueDepth(z, s, &depth);
  EXPECT_EQ(depth.valid[i55], 0);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const int i = depth.index(x, y);
      EXPECT_EQ(depth.valid[i] != 0, (x + y) % 3 != 0 && !(x == 5 && y == 5));
      if (!depth.valid[i]) continue;
      EXPECT_NEAR(depth.idepth[i], s / z(x, y), 1e-6f);
      EXPECT_EQ(depth.idepth_smoothed[i], depth.idepth[i]);
    }
  }
  DepthMap empty;
  empty.Reset(kW, kH);
  EXPECT_EQ(TrueDepthScale(empty, z), 0.0f);
}

TEST(Truth, TrueReadoutVelocityReproducesTheLastRowPose) {
  // A constant twist in the camera: T_w_c(t) = T_w_0 · Exp(t ξ).
  const SE3 T_w_0(SO3::Exp(Vec3(0.1, -0.2, 0.3)), Vec3(1.0, 2.0, -0.5));
  const Vec3 w(0.4, -1.3, 0.2), v_m(0.6, 0.1, -0.3);
  const auto T_w_c_at = [&](double t) { return T_w_0 * SE3(SO3::Exp(t * w), t * v_m); };
  const double t_s = 0.0, t_r = 0.03, metres_per_unit = 0.5;
  const Vec6 nu = TrueReadoutVelocity(T_w_c_at, t_s, t_r, metres_per_unit);
  EXPECT_NEAR((nu.tail<3>() - w).norm(), 0.0, 1e-9);
  EXPECT_NEAR((nu.head<3>() * metres_per_unit - v_m).norm(), 0.0, 1e-9);
  // The aware model's last-row pose (keyframe_rows.h, R1) is the truth's, in keyframe units.
  Vec6 nu_m = nu;
  nu_m.head<3>() *= metres_per_unit;
  const SE3 last = PoseAtRowTime(T_w_c_at(t_s), nu_m, t_r);
  EXPECT_NEAR((last.translation() - T_w_c_at(t_r).translation()).norm(), 0.0, 1e-9);
  EXPECT_NEAR((last.so3().Inverse() * T_w_c_at(t_r).so3()).Log().norm(), 0.0, 1e-9);
}

TEST(Truth, TrueDepthGridAtTheNodes) {
  ImageF z(33, 17, 2.5f);
  z(8, 8) = 0.0f;  // no depth: the plane
  const rs::InverseDepthGrid g = TrueDepthGrid(z, 8, 4.0);
  ASSERT_EQ(g.grid.nodes_x, 5);
  ASSERT_EQ(g.grid.nodes_y, 3);
  EXPECT_FLOAT_EQ(g.at(0, 0), 0.4f);
  EXPECT_FLOAT_EQ(g.at(1, 1), 0.25f);
  EXPECT_FLOAT_EQ(g.at(4, 2), 0.4f);
}

}  // namespace
}  // namespace rsslam::experiments
