#include "rsslam/rs/depth_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace rsslam::rs {
namespace {

PinholeCamera Vga() { return PinholeCamera::Centred(640, 480, 500); }

// A keyframe map with inverse depth `idepth(x, y)` wherever `valid(x, y)`.
DepthMap MakeMap(const PinholeCamera& cam, const std::function<float(int, int)>& idepth,
                 const std::function<bool(int, int)>& valid) {
  DepthMap d;
  d.Reset(cam.width, cam.height);
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      if (!valid(x, y)) continue;
      const int i = d.index(x, y);
      d.valid[i] = 1;
      d.idepth[i] = d.idepth_smoothed[i] = idepth(x, y);
    }
  }
  return d;
}

TEST(DepthGrid, PlaneSeenFromAFrameFurtherBackHasTheFramesDepthEverywhere) {
  const PinholeCamera cam = Vga();
  // A fronto-parallel plane at 2 (keyframe units), the frame 0.5 further back: every point is at
  // depth 2.5 in the frame, and the border the keyframe does not cover is filled.
  const DepthMap map = MakeMap(
      cam, [](int, int) { return 0.5f; }, [](int, int) { return true; });
  const SE3 T_f_kf(SO3(), Vec3(0.0, 0.0, 0.5));
  DepthGridStats st;
  const InverseDepthGrid g = WarpKeyframeDepthToGrid(map, cam, T_f_kf, 8, {}, &st);
  ASSERT_FALSE(g.empty());
  EXPECT_EQ(g.grid, RectifyGrid::For(640, 480, 8));
  EXPECT_GT(st.filled_nodes, 0);  // the shrunk image leaves a border without estimates
  for (float v : g.idepth) EXPECT_NEAR(v, 0.4f, 1e-4f);
}

TEST(DepthGrid, EachNodeGetsTheDepthOfTheSurfaceAtItsPixelAfterTheMotion) {
  const PinholeCamera cam = Vga();
  // Left half of the keyframe at depth 1, right half at 3; the frame moves 0.2 to the right and
  // turns a little: a node's inverse depth is the one of the point that projects there.
  const DepthMap map = MakeMap(
      cam, [](int x, int) { return x < 320 ? 1.0f : 1.0f / 3.0f; }, [](int, int) { return true; });
  const SE3 T_kf_f(SO3::Exp(Vec3(0.0, 0.03, 0.0)), Vec3(0.2, 0.0, 0.0));
  const SE3 T_f_kf = T_kf_f.Inverse();
  const InverseDepthGrid g = WarpKeyframeDepthToGrid(map, cam, T_f_kf, 8, {});
  ASSERT_FALSE(g.empty());
  int checked = 0;
  for (int j = 0; j < g.grid.nodes_y; ++j) {
    for (int i = 0; i < g.grid.nodes_x; ++i) {
      // The ray of the node, intersected with each plane of the keyframe: the surface whose
      // keyframe pixel falls on its own half is the one seen.
      const Vec3 ray_f = cam.Unproject({double(g.grid.NodeX(i)), double(g.grid.NodeY(j))});
      const Vec3 c_kf = T_kf_f.translation(), d_kf = T_kf_f.so3() * ray_f;
      double expected = -1;
      for (double z : {1.0, 3.0}) {
        const double s = (z - c_kf.z()) / d_kf.z();
        const Eigen::Vector2d px = cam.Project(c_kf + s * d_kf);
        if (!cam.InImage(px, 12)) continue;
        if ((z == 1.0) != (px.x() < 320)) continue;
        if (std::abs(px.x() - 320) < 12) continue;  // near the edge: either surface
        expected = 1.0 / (T_f_kf * (c_kf + s * d_kf)).z();
      }
      if (expected < 0) continue;
      ++checked;
      ASSERT_NEAR(g.at(i, j), expected, 2e-3 * expected) << i << " " << j;
    }
  }
  EXPECT_GT(checked, 2500);
}

TEST(DepthGrid, StrayEstimatesAreOutvotedOrClampedAndHolesFilled) {
  const PinholeCamera cam = Vga();
  // Depth 2 on every other column of a central block, one estimate at depth 0.01 inside it,
  // and one alone in an empty region; nothing elsewhere.
  const DepthMap map = MakeMap(
      cam,
      [](int x, int y) { return (x == 300 && y == 200) || (x == 40 && y == 440) ? 100.0f : 0.5f; },
      [](int x, int y) {
        return (x >= 160 && x < 480 && y >= 120 && y < 360 && x % 2 == 0) || (x == 40 && y == 440);
      });
  DepthGridOptions opt;
  opt.fill_rings = 2;
  DepthGridStats st;
  const InverseDepthGrid g = WarpKeyframeDepthToGrid(map, cam, SE3(), 8, opt, &st);
  ASSERT_FALSE(g.empty());
  EXPECT_FLOAT_EQ(st.median_idepth, 0.5f);
  EXPECT_GT(st.median_nodes, 0);
  float lo = 1e9f, hi = 0;
  for (float v : g.idepth) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_FLOAT_EQ(lo, 0.5f);
  EXPECT_FLOAT_EQ(g.at(38, 25), 0.5f);  // the node nearest (300, 200): outvoted by its cell
  EXPECT_FLOAT_EQ(g.at(5, 55), 0.5f * opt.max_ratio_to_median);  // (40, 440), alone: clamped
  EXPECT_FLOAT_EQ(hi, 0.5f * opt.max_ratio_to_median);
}

TEST(DepthGrid, TooFewEstimatesGiveNoGridSoTheRectifierKeepsItsPlane) {
  const PinholeCamera cam = Vga();
  EXPECT_TRUE(WarpKeyframeDepthToGrid(
                  MakeMap(
                      cam, [](int, int) { return 1.0f; }, [](int, int) { return false; }),
                  cam, SE3(), 8, {})
                  .empty());
  // A handful of estimates (one node of 4941) is below min_valid_fraction too.
  const DepthMap few = MakeMap(
      cam, [](int, int) { return 1.0f; }, [](int x, int y) { return x < 4 && y < 4; });
  const InverseDepthGrid g = WarpKeyframeDepthToGrid(few, cam, SE3(), 8, {});
  EXPECT_TRUE(g.empty());
  // Everything behind the frame's camera: nothing lands.
  const DepthMap all = MakeMap(
      cam, [](int, int) { return 1.0f; }, [](int, int) { return true; });
  EXPECT_TRUE(WarpKeyframeDepthToGrid(all, cam, SE3(SO3(), Vec3(0, 0, -2)), 8, {}).empty());
}

TEST(DepthGridOptions, RejectsImpossibleValues) {
  DepthGridOptions o;
  o.max_ratio_to_median = 0.5;
  EXPECT_THROW(o.Check(), InputError);
  o = DepthGridOptions{};
  o.min_valid_fraction = -1;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace rsslam::rs
