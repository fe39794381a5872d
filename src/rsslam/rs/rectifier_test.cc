#include "rsslam/rs/rectifier.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace rsslam::rs {
namespace {

PinholeCamera Vga() {
  PinholeCamera c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 500;
  c.cx = 319.5;
  c.cy = 239.5;
  return c;
}

RollingShutterTiming Timing(double readout) {
  RollingShutterTiming t;
  t.readout_s = readout;
  return t;
}

// A smoothly moving camera: constant twist, T_ref_c(t) = Exp(t ξ).
IntraFrameMotion ConstantTwist(const Vec6& xi_per_s, double t0, double t1) {
  return IntraFrameMotion(t0, SE3::Exp(t0 * xi_per_s), t1, SE3::Exp(t1 * xi_per_s));
}

// Where a world point (in the reference frame) is seen in the RS image: the pixel y whose row
// time puts the camera at the pose that projects the point to y (fixed point on the row).
Eigen::Vector2d ProjectRollingShutter(const PinholeCamera& cam, const RollingShutterTiming& tm,
                                      const IntraFrameMotion& m, double t_f, const Vec3& p_ref) {
  double row = cam.cy;
  Eigen::Vector2d y;
  for (int i = 0; i < 50; ++i) {
    const SE3 T_c_ref = m.T_ref_c(tm.RowTime(t_f, row, cam.height)).Inverse();
    y = cam.Project(T_c_ref * p_ref);
    row = y.y();
  }
  return y;
}

ImageF Texture(int w, int h) {
  ImageF img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      img(x, y) = 128 + 60 * std::sin(0.11 * x + 0.05 * y) + 40 * std::cos(0.07 * y - 0.03 * x);
  return img;
}

TEST(RowWarp, ZeroMotionAndZeroReadoutLeaveTheImageUnchanged) {
  const PinholeCamera cam = Vga();
  const ImageF img = Texture(cam.width, cam.height);
  Vec6 xi;
  xi << 0.5, 0.1, 0.0, 0.3, 1.0, -0.2;
  const RectifierOptions opt;
  for (int c = 0; c < 2; ++c) {
    const IntraFrameMotion motion =
        c == 0 ? IntraFrameMotion::Static(SE3::Exp(0.1 * xi)) : ConstantTwist(xi, 0.0, 0.1);
    const RowWarp warp(cam, Timing(c == 0 ? 0.03 : 0.0), motion, 0.1, opt);
    EXPECT_TRUE(warp.IsIdentity());
    ImageF out;
    std::vector<uint8_t> valid;
    RectifyImage(img, warp, &out, &valid);
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) ASSERT_EQ(out(x, y), img(x, y));
    EXPECT_EQ(std::count(valid.begin(), valid.end(), 0), 0);
  }
}

TEST(RowWarp, ForwardAndInverseMapsAreInverses) {
  const PinholeCamera cam = Vga();
  Vec6 xi;
  xi << 0.6, -0.2, 0.3, 0.8, 2.5, -0.4;  // fast hand-held motion: 2.6 rad/s
  const RowWarp warp(cam, Timing(0.03), ConstantTwist(xi, 0.0, 0.2), 0.2, RectifierOptions{});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(40, 600), uy(40, 440);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d x(ux(rng), uy(rng));
    const Eigen::Vector2d y = warp.SourcePixel(x);
    EXPECT_LT((warp.RectifiedPixel(y) - x).norm(), 1e-6);
  }
}

TEST(RowWarp, RotationModelIsExactForPureRotationAtAnyDepth) {
  const PinholeCamera cam = Vga();
  Vec6 xi;
  xi << 0, 0, 0, 0.5, 3.0, 0.7;  // pure rotation, 3 rad/s about the vertical axis
  const double t_f = 0.1;
  const IntraFrameMotion motion = ConstantTwist(xi, 0.0, t_f);
  const RollingShutterTiming tm = Timing(0.03);
  RectifierOptions opt;
  opt.model = RectifyModel::kRotation;
  const RowWarp warp(cam, tm, motion, t_f, opt);
  const SE3 T_f_ref = motion.T_ref_c(t_f).Inverse();
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> ux(60, 580), uy(60, 420), ud(0.3, 20.0);
  int checked = 0;
  for (int i = 0; i < 300; ++i) {
    // A point seen at (u, v) in the t_f camera at a random depth.
    const Vec3 p_f = ud(rng) * cam.Unproject({ux(rng), uy(rng)});
    const Vec3 p_ref = T_f_ref.Inverse() * p_f;
    const Eigen::Vector2d y = ProjectRollingShutter(cam, tm, motion, t_f, p_ref);
    if (!cam.InImage(y)) continue;
    ++checked;
    EXPECT_LT((warp.RectifiedPixel(y) - cam.Project(p_f)).norm(), 1e-3);
    EXPECT_LT((warp.SourcePixel(cam.Project(p_f)) - y).norm(), 1e-3);
  }
  EXPECT_GT(checked, 200);
}

TEST(RowWarp, TranslationModelIsExactOnItsPlaneAndBetterThanRotationOffIt) {
  const PinholeCamera cam = Vga();
  Vec6 xi;
  xi << 1.0, 0.2, 0.3, 0.2, 1.0, 0.1;  // 1 m/s sideways with some rotation
  const double t_f = 0.1, plane = 2.0;
  const IntraFrameMotion motion = ConstantTwist(xi, 0.0, t_f);
  const RollingShutterTiming tm = Timing(0.03);
  RectifierOptions full, rot;
  full.plane_depth = plane;
  rot.model = RectifyModel::kRotation;
  const RowWarp w_full(cam, tm, motion, t_f, full), w_rot(cam, tm, motion, t_f, rot);
  const SE3 T_ref_f = motion.T_ref_c(t_f);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(60, 580), uy(60, 420);
  double err_full_off = 0, err_rot_off = 0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d px(ux(rng), uy(rng));
    // On the plane z = Z_p of the t_f camera: exact.
    const Vec3 on = plane * cam.Unproject(px);
    const Eigen::Vector2d y_on = ProjectRollingShutter(cam, tm, motion, t_f, T_ref_f * on);
    EXPECT_LT((w_full.RectifiedPixel(y_on) - px).norm(), 1e-3);
    // At 1.5× the plane's depth: both models err, the translation model less.
    const Vec3 off = 1.5 * plane * cam.Unproject(px);
    const Eigen::Vector2d y_off = ProjectRollingShutter(cam, tm, motion, t_f, T_ref_f * off);
    err_full_off += (w_full.RectifiedPixel(y_off) - px).norm();
    err_rot_off += (w_rot.RectifiedPixel(y_off) - px).norm();
  }
  EXPECT_LT(err_full_off, 0.5 * err_rot_off);
}

TEST(RowWarp, PerPointDepthIsExactAtAnyDepthUnderTranslationAndRotation) {
  const PinholeCamera cam = Vga();
  Vec6 xi;
  xi << 1.0, 0.2, 0.3, 0.2, 1.0, 0.1;  // 1 m/s sideways with some rotation
  const double t_f = 0.1;
  const IntraFrameMotion motion = ConstantTwist(xi, 0.0, t_f);
  const RollingShutterTiming tm = Timing(0.03);
  RectifierOptions opt;
  opt.plane_depth = 2.0;
  const RowWarp warp(cam, tm, motion, t_f, opt);
  const SE3 T_ref_f = motion.T_ref_c(t_f);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> ux(60, 580), uy(60, 420), ud(0.4, 8.0);
  double err_plane = 0;
  int checked = 0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector2d px(ux(rng), uy(rng));
    const double z = ud(rng);
    const Eigen::Vector2d y =
        ProjectRollingShutter(cam, tm, motion, t_f, T_ref_f * (z * cam.Unproject(px)));
    if (!cam.InImage(y)) continue;
    ++checked;
    EXPECT_LT((warp.SourcePixel(px, 1.0 / z) - y).norm(), 1e-3);
    EXPECT_LT((warp.RectifiedPixel(y, 1.0 / z) - px).norm(), 1e-3);
    err_plane += (warp.SourcePixel(px) - y).norm();
  }
  EXPECT_GT(checked, 250);
  EXPECT_GT(err_plane / checked, 1.0);  // the plane model is pixels off at these depths
}

TEST(RowWarp, ConstantDepthGridAtThePlaneGivesThePlaneModelsImage) {
  const PinholeCamera cam = Vga();
  const ImageF img = Texture(cam.width, cam.height);
  Vec6 xi;
  xi << 1.0, 0.2, 0.3, 0.2, 1.0, 0.1;
  const IntraFrameMotion motion = ConstantTwist(xi, 0.0, 0.1);
  RectifierOptions opt;
  opt.plane_depth = 2.0;
  InverseDepthGrid grid;
  grid.grid = RectifyGrid::For(cam.width, cam.height, opt.grid_step_px);
  grid.idepth.assign(grid.grid.size(), 0.5f);
  const RowWarp plane(cam, Timing(0.03), motion, 0.1, opt);
  const RowWarp with_grid(cam, Timing(0.03), motion, 0.1, opt, grid);
  EXPECT_FALSE(plane.has_depth_grid());
  EXPECT_TRUE(with_grid.has_depth_grid());
  ImageF a, b;
  RectifyImage(img, plane, &a);
  RectifyImage(img, with_grid, &b);
  double max_diff = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      max_diff = std::max<double>(max_diff, std::abs(a(x, y) - b(x, y)));
  EXPECT_LT(max_diff, 1e-3);
  // A grid twice as near moves the image (the depth is used), zero motion does not.
  grid.idepth.assign(grid.grid.size(), 1.0f);
  RectifyImage(img, RowWarp(cam, Timing(0.03), motion, 0.1, opt, grid), &b);
  max_diff = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      max_diff = std::max<double>(max_diff, std::abs(a(x, y) - b(x, y)));
  EXPECT_GT(max_diff, 10.0);
  for (int c = 0; c < 2; ++c) {
    const IntraFrameMotion m = c == 0 ? IntraFrameMotion::Static(SE3::Exp(0.1 * xi)) : motion;
    const RowWarp still(cam, Timing(c == 0 ? 0.03 : 0.0), m, 0.1, opt, grid);
    EXPECT_TRUE(still.IsIdentity());
    RectifyImage(img, still, &b);
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) ASSERT_EQ(b(x, y), img(x, y));
  }
}

TEST(RowWarp, BottomToTopReadoutPutsTheFirstRowAtTheBottom) {
  const PinholeCamera cam = Vga();
  Vec6 xi;
  xi << 0, 0, 0, 0, 2.0, 0;
  RollingShutterTiming tm = Timing(0.03);
  tm.row_order = RowOrder::kBottomToTop;
  RectifierOptions opt;
  opt.model = RectifyModel::kRotation;
  const RowWarp warp(cam, tm, ConstantTwist(xi, 0.0, 0.1), 0.1, opt);
  // The bottom row was exposed at t_f: unchanged; the top row moved by ≈ f ω t_r.
  const Eigen::Vector2d bottom(320, 479), top(320, 0);
  EXPECT_LT((warp.RectifiedPixel(bottom) - bottom).norm(), 1e-6);
  EXPECT_NEAR((warp.RectifiedPixel(top) - top).norm(), 500 * 2.0 * 0.03 * 479.0 / 480, 1.0);
}

TEST(RectifierOptions, RejectsImpossibleValues) {
  RectifierOptions o;
  o.plane_depth = 0;
  EXPECT_THROW(o.Check(), InputError);
  o = RectifierOptions{};
  o.grid_step_px = 0;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace rsslam::rs
