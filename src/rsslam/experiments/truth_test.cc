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

TEST(Truth, SpreadPointsMaskCoversTheLowestVarianceEstimateOfEachCell) {
  // 64 × 48 with budget 12: cells of sqrt(64·48/12) = 16 pixels, 4 × 3 of them.
  constexpr int kW = 64, kH = 48, kCell = 16;
  DepthMap depth;
  depth.Reset(kW, kH);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> var(0.1f, 1.0f);
  for (int i = 0; i < kW * kH; ++i) {
    depth.valid[i] = i % 2;
    depth.idepth_var[i] = var(rng);
    depth.idepth[i] = depth.idepth_smoothed[i] = 0.5f;
  }
  for (int i = 0; i < kCell * kW; ++i) depth.valid[i] = 0;  // the first row of cells: none
  const SpreadPoints points = SelectSpreadPoints(depth, 12);
  ASSERT_EQ(points.cell, kCell);
  const std::vector<uint8_t> mask = SpreadPointsMask(depth, points);
  int covered = 0;
  for (uint8_t m : mask) covered += m;
  int expected = 0;
  for (int cy = 1; cy < kH / kCell; ++cy) {
    for (int cx = 0; cx < kW / kCell; ++cx) {
      int best = -1;
      for (int y = cy * kCell; y < (cy + 1) * kCell; ++y) {
        for (int x = cx * kCell; x < (cx + 1) * kCell; ++x) {
          const int i = depth.index(x, y);
          if (depth.valid[i] && (best < 0 || depth.idepth_var[i] < depth.idepth_var[best])) best = i;
        }
      }
      ASSERT_GE(best, 0);
      const int bx = best % kW, by = best / kW;
      for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          const int x = bx + dx, y = by + dy;
          if (x < 0 || y < 0 || x >= kW || y >= kH) continue;
          EXPECT_EQ(mask[depth.index(x, y)] != 0 || std::abs(dx) + std::abs(dy) > 2, true);
        }
      }
      expected += 13;
    }
  }
  // Diamonds of neighbouring cells may overlap or be cut at the border: at most 13 per cell.
  EXPECT_LE(covered, expected);
  EXPECT_GE(covered, expected / 2);
  for (int i = 0; i < kCell * kW - 2 * kW; ++i) EXPECT_EQ(mask[i], 0) << i;

  // Only the masked estimates take the true depth.
  ImageF z(kW, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) z(x, y) = 2.0f;
  ReplaceWithTrueDepth(z, 0.3f, &depth, &mask);
  for (int i = 0; i < kW * kH; ++i) {
    if (!depth.valid[i]) continue;
    EXPECT_FLOAT_EQ(depth.idepth[i], mask[i] ? 0.15f : 0.5f) << i;
  }
}

TEST(Truth, CorrectTowardsTrueDepthRemovesASmoothErrorAndKeepsTheScale) {
  // Estimates off by a factor e^(0.3 x / W) and a global 1.5: a log error linear in x, which the
  // bilinear field between the cells' centres reproduces away from the outer half cells.
  constexpr int kW = 64, kH = 48;
  const float s_true = 0.4f;
  ImageF z(kW, kH);
  DepthMap depth;
  depth.Reset(kW, kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      z(x, y) = 1.0f + 0.03f * y;
      const int i = depth.index(x, y);
      depth.valid[i] = (x + 2 * y) % 5 != 0;
      depth.idepth_var[i] = 0.01f * (1 + (x * 7 + y * 3) % 11);
      depth.idepth[i] = depth.idepth_smoothed[i] =
          static_cast<float>(1.5 * s_true / z(x, y) * std::exp(0.3 * (x + 0.5) / kW));
    }
  }
  const float s = TrueDepthScale(depth, z);  // the keyframe's scale, which the correction keeps
  const SpreadPoints points = SelectSpreadPoints(depth, 48);  // cells of 8 pixels
  ASSERT_EQ(points.cell, 8);
  CorrectTowardsTrueDepth(z, s, points, &depth);
  double lo = 1e9, hi = -1e9;
  for (int y = 0; y < kH; ++y) {
    for (int x = 8; x < kW - 8; ++x) {
      const int i = depth.index(x, y);
      if (!depth.valid[i]) continue;
      const double e = std::log(depth.idepth[i] * z(x, y) / s);
      lo = std::min(lo, e);
      hi = std::max(hi, e);
      EXPECT_EQ(depth.idepth_smoothed[i], depth.idepth[i]);
      // The scale stays: within the residual shape of the median (half a cell's slope).
      EXPECT_NEAR(e, 0.0, 0.3 * 8 / kW) << x << ' ' << y;
    }
  }
  // Before, e spread over 0.3 · 48 / 64 in this range of x; the points sit anywhere in their
  // cells, so the field is flat to within a cell's share of the slope.
  EXPECT_LT(hi - lo, 0.3 * 8 / kW);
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
