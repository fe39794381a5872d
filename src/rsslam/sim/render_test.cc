#include "rsslam/sim/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "rsslam/testing/sim_scene.h"
#include "rsslam/sim/trajectory.h"

namespace rsslam::sim {
namespace {

using testing::SmallCamera;
using testing::SmallRoom;

SE3 StartPose() {
  MotionOptions o;
  o.seed = 2;
  return MakeTrajectory(o, SmallRoom()).T_w_c(1.0);
}

bool SameImage(const ImageF& a, const ImageF& b) {
  if (!a.SameSize(b)) return false;
  for (int y = 0; y < a.height(); ++y)
    if (std::memcmp(a.row(y), b.row(y), sizeof(float) * a.width()) != 0) return false;
  return true;
}

TEST(Renderer, SceneSurfacePointsLandOnTheirAnalyticPixels) {
  // For points X on the scene's rectangles, project X analytically. On a plane, inverse depth is
  // affine in pixel coordinates, so bilinear interpolation of the rendered depth's inverse at
  // the analytic pixel must give 1/z(X); the error divided by the inverse-depth gradient is how
  // far (in pixels) the rendered geometry is from where it should be.
  const PinholeCamera cam = SmallCamera(160, 120);
  const Renderer renderer(SmallRoom(), cam, RenderOptions{});
  int checked = 0;
  double worst_px = 0;
  for (double t : {0.5, 3.0, 6.0, 9.0}) {
    MotionOptions mo;
    mo.seed = 5;
    const SE3 T_w_c = MakeTrajectory(mo, SmallRoom()).T_w_c(t);
    const SE3 T_c_w = T_w_c.Inverse();
    const RenderedFrame f = renderer.RenderGlobalShutter(T_w_c);
    for (const SceneSurface& s : SmallRoom().Surfaces()) {
      for (int i = 1; i < 30; ++i) {
        for (int j = 1; j < 30; ++j) {
          const Vec3 X = s.origin_w + (s.size_u_m * i / 30) * s.u_w + (s.size_v_m * j / 30) * s.v_w;
          const Vec3 p_c = T_c_w * X;
          if (p_c.z() < 0.1) continue;
          const Eigen::Vector2d px = cam.Project(p_c);
          if (!cam.InImage(px, 2.0)) continue;
          const int x0 = static_cast<int>(px.x()), y0 = static_cast<int>(px.y());
          // The 4×4 neighbourhood must see this same plane (X visible, not near an edge).
          bool on_plane = true;
          for (int dy = -1; dy <= 2 && on_plane; ++dy)
            for (int dx = -1; dx <= 2 && on_plane; ++dx) {
              const double z = f.depth(x0 + dx, y0 + dy);
              const Vec3 P = T_w_c * (cam.Unproject({x0 + dx, y0 + dy}) * z);
              on_plane = z > 0 && std::abs(s.PlaneDistance(P)) < 1e-4;
            }
          if (!on_plane) continue;
          auto idepth = [&](int x, int y) { return 1.0 / f.depth(x, y); };
          const double fx = px.x() - x0, fy = px.y() - y0;
          const double interp = (1 - fy) * ((1 - fx) * idepth(x0, y0) + fx * idepth(x0 + 1, y0)) +
                                fy * ((1 - fx) * idepth(x0, y0 + 1) + fx * idepth(x0 + 1, y0 + 1));
          const double gx = idepth(x0 + 1, y0) - idepth(x0, y0);
          const double gy = idepth(x0, y0 + 1) - idepth(x0, y0);
          const double grad = std::hypot(gx, gy);
          if (grad < 1e-3) continue;  // fronto-parallel: depth says nothing about position
          const double err_px = std::abs(interp - 1.0 / p_c.z()) / grad;
          worst_px = std::max(worst_px, err_px);
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 200);
  EXPECT_LT(worst_px, 0.1);
}

TEST(Renderer, DepthUnprojectsOntoTheHitSurface) {
  const PinholeCamera cam = SmallCamera(96, 72);
  const Renderer renderer(SmallRoom(), cam, RenderOptions{});
  const SE3 T_w_c = StartPose();
  const RenderedFrame f = renderer.RenderGlobalShutter(T_w_c);
  for (int y = 0; y < cam.height; y += 3) {
    for (int x = 0; x < cam.width; x += 3) {
      const double z = f.depth(x, y);
      ASSERT_GT(z, 0.5);
      const Vec3 P = T_w_c * (cam.Unproject({x, y}) * z);
      double nearest = 1e9;
      for (const SceneSurface& s : SmallRoom().Surfaces())
        nearest = std::min(nearest, std::abs(s.PlaneDistance(P)));
      EXPECT_LT(nearest, 2e-5 * z);  // float depth
    }
  }
}

TEST(Renderer, ZeroMotionRollingShutterEqualsGlobalShutter) {
  const PinholeCamera cam = SmallCamera(96, 72);
  const Renderer renderer(SmallRoom(), cam, RenderOptions{});
  const SE3 T = StartPose();
  const RenderedFrame gs = renderer.RenderGlobalShutter(T);
  const RenderedFrame rs =
      renderer.RenderRollingShutter([&](double) { return T; }, 2.0, 0.03, FrameEffects{});
  EXPECT_TRUE(SameImage(gs.image, rs.image));
  EXPECT_TRUE(SameImage(gs.depth, rs.depth));
  EXPECT_TRUE(
      SameImage(gs.image, renderer.RenderRollingShutter([&](double) { return T; }, 0, 0.03)));
}

// Horizontal shift s (sub-pixel, 0.02 px steps) that best maps row `ref_row` of `ref` onto row
// `row` of `img`: img(x) ≈ ref(x − s), over the central columns ± half_window.
double RowShift(const ImageF& ref, int ref_row, const ImageF& img, int row, int half_window) {
  const int c = img.width() / 2;
  double best_s = 0, best = 1e300;
  for (double s = -25.0; s <= 25.0; s += 0.02) {
    double ssd = 0;
    for (int x = c - half_window; x <= c + half_window; ++x) {
      const double xr = x - s;
      const int i = static_cast<int>(std::floor(xr));
      const double a = xr - i;
      const double v = (1 - a) * ref(i, ref_row) + a * ref(i + 1, ref_row);
      ssd += (img(x, row) - v) * (img(x, row) - v);
    }
    if (ssd < best) {
      best = ssd;
      best_s = s;
    }
  }
  return best_s;
}

struct RotationCase {
  Vec3 axis;  // in the camera frame
  const char* name;
};

TEST(Renderer, RollingShutterUnderPureRotationShiftsRowsByOmegaTimesRowTime) {
  const PinholeCamera cam = SmallCamera(320, 240);
  const double omega = 1.5, readout = 0.03;  // rad/s, s
  const int last = cam.height - 1;
  const double theta_last = omega * readout * last / cam.height;
  for (const RotationCase& rc :
       {RotationCase{Vec3::UnitY(), "vertical"}, RotationCase{Vec3::UnitZ(), "optical"}}) {
    RenderOptions ro;
    ro.supersample = 1;  // exact first-row comparison (edge supersampling looks at row 1)
    const Renderer renderer(SmallRoom(), cam, ro);
    const SE3 T0 = StartPose();
    auto pose = [&](double t) { return T0 * SE3(SO3::Exp(rc.axis * omega * t), Vec3::Zero()); };
    const RenderedFrame gs = renderer.RenderGlobalShutter(pose(0.0));
    const RenderedFrame rs = renderer.RenderRollingShutter(pose, 0.0, readout, FrameEffects{});
    // First row: exposed at the global-shutter time.
    EXPECT_EQ(std::memcmp(gs.image.row(0), rs.image.row(0), sizeof(float) * cam.width), 0)
        << rc.name;
    // Last row: shifted by the rotation during the readout. Rotating the camera by +θ about its
    // y axis moves image content by −f·θ; about its optical axis, the last row (at y − cy below
    // the centre) moves sideways by +(y − cy)·θ.
    const double measured = RowShift(gs.image, last, rs.image, last, rc.axis.z() ? 25 : 60);
    const double expected = rc.axis.y() ? -cam.fx * theta_last : (last - cam.cy) * theta_last;
    EXPECT_NEAR(measured, expected, 0.05 * std::abs(expected)) << rc.name;
    EXPECT_GT(std::abs(expected), 5.0);
  }
  // With edge supersampling on, the first row still matches almost everywhere.
  const Renderer renderer(SmallRoom(), cam, RenderOptions{});
  const SE3 T0 = StartPose();
  auto pose = [&](double t) { return T0 * SE3(SO3::Exp(Vec3::UnitY() * omega * t), Vec3::Zero()); };
  const ImageF gs = renderer.RenderGlobalShutter(pose(0)).image;
  const ImageF rs = renderer.RenderRollingShutter(pose, 0.0, readout);
  int equal = 0;
  for (int x = 0; x < cam.width; ++x) equal += gs(x, 0) == rs(x, 0);
  EXPECT_GT(equal, 0.97 * cam.width);
}

TEST(Renderer, NoiseAndExposureAreAppliedDeterministically) {
  const PinholeCamera cam = SmallCamera(96, 72);
  RenderOptions noisy;
  noisy.noise_sigma = 4.0;
  noisy.noise_seed = 11;
  const Renderer clean_r(SmallRoom(), cam, RenderOptions{});
  const Renderer noisy_r(SmallRoom(), cam, noisy);
  const SE3 T = StartPose();
  const ImageF clean = clean_r.RenderGlobalShutter(T).image;
  FrameEffects fx;
  fx.noise_key = 7;
  const ImageF a = noisy_r.RenderGlobalShutter(T, fx).image;
  const ImageF b = noisy_r.RenderGlobalShutter(T, fx).image;
  fx.noise_key = 8;
  const ImageF c = noisy_r.RenderGlobalShutter(T, fx).image;
  EXPECT_TRUE(SameImage(a, b));
  EXPECT_FALSE(SameImage(a, c));
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      if (clean(x, y) < 20 || clean(x, y) > 235) continue;  // away from clamping
      const double d = a(x, y) - clean(x, y);
      sum += d;
      sum2 += d * d;
      ++n;
    }
  ASSERT_GT(n, 1000);
  EXPECT_NEAR(sum / n, 0.0, 0.4);
  EXPECT_NEAR(std::sqrt(sum2 / n), 4.0, 0.4);

  FrameEffects exposure;
  exposure.gain = 1.25;
  exposure.offset = -10.0;
  const ImageF e = clean_r.RenderGlobalShutter(T, exposure).image;
  for (int y = 0; y < cam.height; y += 5)
    for (int x = 0; x < cam.width; x += 5)
      EXPECT_NEAR(e(x, y), std::clamp(1.25f * clean(x, y) - 10.0f, 0.0f, 255.0f), 1e-3);
}

TEST(Renderer, ResultDoesNotDependOnThreadCount) {
  const PinholeCamera cam = SmallCamera(96, 72);
  RenderOptions one;
  one.num_threads = 1;
  RenderOptions three;
  three.num_threads = 3;
  const SE3 T = StartPose();
  EXPECT_TRUE(SameImage(Renderer(SmallRoom(), cam, one).RenderGlobalShutter(T).image,
                        Renderer(SmallRoom(), cam, three).RenderGlobalShutter(T).image));
}

TEST(Renderer, BadOptionsAreInputErrors) {
  const PinholeCamera cam = SmallCamera(32, 24);
  RenderOptions o;
  o.supersample = 0;
  EXPECT_THROW(Renderer(SmallRoom(), cam, o), InputError);
  o = RenderOptions{};
  o.noise_sigma = -1;
  EXPECT_THROW(Renderer(SmallRoom(), cam, o), InputError);
  PinholeCamera bad = cam;
  bad.fx = 0;
  EXPECT_THROW(Renderer(SmallRoom(), bad, RenderOptions{}), InputError);
  const Renderer r(SmallRoom(), cam, RenderOptions{});
  EXPECT_THROW(r.RenderRollingShutter([](double) { return SE3(); }, 0.0, -0.01), InputError);
}

}  // namespace
}  // namespace rsslam::sim
