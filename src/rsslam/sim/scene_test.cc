#include "rsslam/sim/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "rsslam/image/image_io.h"
#include "rsslam/testing/sim_scene.h"
#include "support/test_paths.h"

namespace rsslam::sim {
namespace {

using testing::SmallBoxes;
using testing::SmallCamera;
using testing::SmallRoom;

// Brute force: the nearest intersection of a ray with any scene rectangle (each one plane test).
double NearestRectangleHit(const Scene& scene, const Vec3& o, const Vec3& d, int* surface) {
  double best = std::numeric_limits<double>::infinity();
  *surface = -1;
  const auto& surfaces = scene.Surfaces();
  for (size_t i = 0; i < surfaces.size(); ++i) {
    const SceneSurface& s = surfaces[i];
    const double denom = s.normal_w.dot(d);
    if (std::abs(denom) < 1e-12) continue;
    const double t = s.normal_w.dot(s.origin_w - o) / denom;
    if (t <= 0 || t >= best) continue;
    const Vec3 r = o + t * d - s.origin_w;
    const double a = r.dot(s.u_w), b = r.dot(s.v_w);
    if (a < -1e-9 || a > s.size_u_m + 1e-9 || b < -1e-9 || b > s.size_v_m + 1e-9) continue;
    best = t;
    *surface = static_cast<int>(i);
  }
  return best;
}

Vec3 RandomPointIn(const Vec3& mn, const Vec3& mx, std::mt19937* rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return mn + (mx - mn).cwiseProduct(Vec3(u(*rng), u(*rng), u(*rng)));
}

Vec3 RandomUnit(std::mt19937* rng) {
  std::normal_distribution<double> n;
  return Vec3(n(*rng), n(*rng), n(*rng)).normalized();
}

TEST(Scene, CastFindsTheNearestSurfaceLikeBruteForce) {
  std::mt19937 rng(7);
  for (const Scene* scene : {&SmallRoom(), &SmallBoxes()}) {
    const SceneBounds& b = scene->Bounds();
    int checked = 0;
    for (int i = 0; i < 2500; ++i) {
      // Origins anywhere in the room outside boxes (harder than the camera region).
      const Vec3 o = RandomPointIn(b.room_min_w, b.room_max_w, &rng);
      if (!scene->IsFree(o, 0.01)) continue;
      const Vec3 d = RandomUnit(&rng);
      SceneHit hit;
      ASSERT_TRUE(scene->CastHit(o, d, 1e-3, &hit));
      int expected_surface;
      const double expected = NearestRectangleHit(*scene, o, d, &expected_surface);
      ASSERT_NEAR(hit.distance, expected, 1e-9) << "ray " << i;
      ASSERT_EQ(hit.surface, expected_surface) << "ray " << i;
      // The hit point lies on the surface's plane.
      EXPECT_NEAR(scene->Surfaces()[hit.surface].PlaneDistance(o + hit.distance * d), 0.0, 1e-9);
      EXPECT_GE(hit.intensity, 0.0f);
      EXPECT_LE(hit.intensity, 255.0f);
      double dist;
      float intensity;
      ASSERT_TRUE(scene->Cast(o, d, 1e-3, &dist, &intensity));
      EXPECT_EQ(dist, hit.distance);
      EXPECT_EQ(intensity, hit.intensity);
      ++checked;
    }
    EXPECT_GT(checked, 900);
  }
  // Outside the room nothing is hit.
  double dist;
  float intensity;
  EXPECT_FALSE(SmallRoom().Cast(Vec3(10, 0, 0), Vec3(-1, 0, 0), 1e-3, &dist, &intensity));
}

// Distance from a point to a rectangle.
double DistanceToRectangle(const SceneSurface& s, const Vec3& p) {
  const Vec3 r = p - s.origin_w;
  const double a = std::clamp(r.dot(s.u_w), 0.0, s.size_u_m);
  const double b = std::clamp(r.dot(s.v_w), 0.0, s.size_v_m);
  return (p - (s.origin_w + a * s.u_w + b * s.v_w)).norm();
}

TEST(Scene, FreeRegionKeepsClearOfEverySurface) {
  for (const Scene* scene : {&SmallRoom(), &SmallBoxes()}) {
    const SceneBounds& b = scene->Bounds();
    double nearest = 1e9;
    for (int ix = 0; ix <= 6; ++ix)
      for (int iy = 0; iy <= 6; ++iy)
        for (int iz = 0; iz <= 6; ++iz) {
          const Vec3 f(ix / 6.0, iy / 6.0, iz / 6.0);
          const Vec3 p = b.free_min_w + (b.free_max_w - b.free_min_w).cwiseProduct(f);
          EXPECT_TRUE(scene->IsFree(p, 0.85));
          for (const SceneSurface& s : scene->Surfaces())
            nearest = std::min(nearest, DistanceToRectangle(s, p));
        }
    EXPECT_GT(nearest, 0.85);
    EXPECT_GE(scene->Boxes().size(), 6u);
  }
}

TEST(Scene, TexturesHaveStructureAtSeveralScalesAndSomeLowTextureRegions) {
  const Scene& scene = SmallRoom();
  int textured = 0, plain = 0;
  // Intensity statistics per surface from rays at its texture: sample its rectangle directly.
  for (const SceneSurface& s : scene.Surfaces()) {
    // Differences between points 2 cm and 50 cm apart on the surface (fine and coarse scales).
    double fine = 0, coarse = 0;
    int n = 0;
    for (int i = 1; i < 40; ++i) {
      for (int j = 1; j < 10; ++j) {
        const double a = s.size_u_m * i / 40.0, c = s.size_v_m * j / 10.0;
        if (a + 0.5 > s.size_u_m) continue;
        const Vec3 p = s.origin_w + a * s.u_w + c * s.v_w;
        auto value = [&](const Vec3& q) {
          // Look at the point from 1 m in front of the surface.
          const Vec3 o = q + s.normal_w * 1.0;
          double dist;
          float v = 0;
          scene.Cast(o, -s.normal_w, 1e-3, &dist, &v);
          return static_cast<double>(v);
        };
        if (!scene.IsFree(p + s.normal_w, 0.0)) continue;
        const double v0 = value(p);
        fine += std::abs(value(p + 0.02 * s.u_w) - v0);
        coarse += std::abs(value(p + 0.5 * s.u_w) - v0);
        ++n;
      }
    }
    if (n < 20) continue;
    fine /= n;
    coarse /= n;
    if (fine > 3.0 && coarse > 8.0) ++textured;
    if (fine < 1.0) ++plain;
  }
  EXPECT_GE(textured, 10);
  EXPECT_GE(plain, 1);
}

// Renders a view with Scene::Cast (footprint 0 = no filtering, or the pixel's footprint).
ImageF CastView(const Scene& scene, const PinholeCamera& cam, const SE3& T_w_c, bool filtered) {
  ImageF img(cam.width, cam.height);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Vec3 d_c = cam.Unproject({x, y});
      const Vec3 d = T_w_c.so3() * d_c.normalized();
      double dist;
      float v = 0;
      scene.Cast(T_w_c.translation(), d, filtered ? 1.0 / (cam.fx * d_c.norm()) : 0.0, &dist, &v);
      img(x, y) = v;
    }
  return img;
}

// Error of a one-sample-per-pixel view against the pixel-area average (6×6 point samples per
// pixel), relative to the image's own contrast.
double AreaAverageError(const Scene& scene, bool filtered) {
  // A wide, low-resolution camera: a pixel covers ~15 texels at 4 m, the case aliasing shows.
  PinholeCamera cam = SmallCamera(48, 36);
  cam.fx = cam.fy = 15.0;
  const SE3 pose(SO3::Exp(Vec3(0.0, 0.3, 0.0)), Vec3(0.3, 0.1, -0.4));
  const ImageF img = CastView(scene, cam, pose, filtered);
  double err = 0, var = 0, mean = 0;
  std::vector<double> ref(cam.width * cam.height);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      double sum = 0;
      for (int j = 0; j < 6; ++j)
        for (int i = 0; i < 6; ++i) {
          const Vec3 d_c = cam.Unproject({x + (i + 0.5) / 6 - 0.5, y + (j + 0.5) / 6 - 0.5});
          double dist;
          float v = 0;
          scene.Cast(pose.translation(), pose.so3() * d_c.normalized(), 0.0, &dist, &v);
          sum += v;
        }
      ref[y * cam.width + x] = sum / 36;
      mean += sum / 36;
    }
  mean /= ref.size();
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const double r = ref[y * cam.width + x];
      err += (img(x, y) - r) * (img(x, y) - r);
      var += (r - mean) * (r - mean);
    }
  return std::sqrt(err / var);
}

TEST(Scene, MipFilteringApproximatesThePixelAreaAverage) {
  const double filtered = AreaAverageError(SmallRoom(), true);
  const double raw = AreaAverageError(SmallRoom(), false);  // point sampling aliases
  EXPECT_LT(filtered, 0.6);
  EXPECT_GT(raw, 1.5 * filtered);
}

TEST(Scene, SameSeedSameTexturesDifferentSeedDifferent) {
  SceneOptions o;
  o.seed = 3;
  o.texels_per_m = 80.0;
  o.num_threads = 1;  // also: the result does not depend on the thread count
  const Scene again = Scene::Build(o);
  o.seed = 4;
  o.num_threads = 0;
  const Scene other = Scene::Build(o);
  const PinholeCamera cam = SmallCamera(64, 48);
  const SE3 pose(SO3::Exp(Vec3(0.1, 0.7, 0.0)), Vec3(0.2, 0.0, 0.1));
  const ImageF a = CastView(SmallRoom(), cam, pose, true);
  const ImageF b = CastView(again, cam, pose, true);
  const ImageF c = CastView(other, cam, pose, true);
  double diff_same = 0, diff_other = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      diff_same += std::abs(a(x, y) - b(x, y));
      diff_other += std::abs(a(x, y) - c(x, y));
    }
  EXPECT_EQ(diff_same, 0.0);
  EXPECT_GT(diff_other / (cam.width * cam.height), 10.0);
}

TEST(Scene, UserPhotosGoOnTheWalls) {
  const auto dir = rsslam::testing::ScratchDir("sim_photo");
  // A photo whose left half is dark and right half bright.
  ImageF photo(64, 32);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) photo(x, y) = x < 32 ? 40.0f : 210.0f;
  const std::string path = (dir / "photo.png").string();
  SaveImagePng8(photo, path);
  SceneOptions o;
  o.texels_per_m = 40.0;
  o.texture_files = {path};
  const Scene scene = Scene::Build(o);
  for (int wall : {0, 1, 4, 5}) {
    const SceneSurface& s = scene.Surfaces()[wall];
    auto at = [&](double fu) {
      const Vec3 p = s.origin_w + fu * s.size_u_m * s.u_w + 0.5 * s.size_v_m * s.v_w;
      double dist;
      float v = 0;
      EXPECT_TRUE(scene.Cast(p + 0.5 * s.normal_w, -s.normal_w, 1e-3, &dist, &v));
      return v;
    };
    EXPECT_NEAR(at(0.2), 40.0f, 1.0f) << wall;
    EXPECT_NEAR(at(0.8), 210.0f, 1.0f) << wall;
  }
}

TEST(Scene, OptionsAreChecked) {
  SceneOptions o;
  o.texels_per_m = 0.0;
  EXPECT_THROW(Scene::Build(o), InputError);
  o = SceneOptions{};
  o.texture_files = {"does/not/exist.png"};
  EXPECT_THROW(Scene::Build(o), InputError);
}

}  // namespace
}  // namespace rsslam::sim
