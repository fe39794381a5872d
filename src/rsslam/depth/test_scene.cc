#include "rsslam/depth/test_scene.h"

#include <cmath>
#include <cstdint>
#include <limits>

namespace rsslam::depth::testing {

namespace {

float Hash01(int64_t ix, int64_t iy, uint32_t seed) {
  uint64_t h = static_cast<uint64_t>(ix) * 0x9E3779B97F4A7C15ull ^
               static_cast<uint64_t>(iy) * 0xC2B2AE3D27D4EB4Full ^ (uint64_t{seed} << 32);
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDull;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ull;
  h ^= h >> 33;
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}

double Smooth(double t) { return t * t * (3 - 2 * t); }

double ValueNoise(double u, double v, uint32_t seed) {
  const double fu = std::floor(u), fv = std::floor(v);
  const int64_t iu = static_cast<int64_t>(fu), iv = static_cast<int64_t>(fv);
  const double a = Smooth(u - fu), b = Smooth(v - fv);
  const double n00 = Hash01(iu, iv, seed), n10 = Hash01(iu + 1, iv, seed);
  const double n01 = Hash01(iu, iv + 1, seed), n11 = Hash01(iu + 1, iv + 1, seed);
  return (1 - b) * ((1 - a) * n00 + a * n10) + b * ((1 - a) * n01 + a * n11);
}

float Texture(double u, double v, uint32_t seed) {
  double sum = 0, amp = 1, norm = 0;
  double period = 0.64;
  for (int octave = 0; octave < 4; ++octave) {
    sum += amp * ValueNoise(u / period, v / period, seed * 7919u + octave);
    norm += amp;
    amp *= 0.8;
    period *= 0.5;
  }
  // Mean 0.5; stretch the contrast so most of [0, 255] is used.
  const double c = 0.5 + 2.2 * (sum / norm - 0.5);
  return static_cast<float>(255.0 * std::fmin(1.0, std::fmax(0.0, c)));
}

}  // namespace

RectScene RectScene::Default() {
  RectScene s;
  const Vec3 ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
  s.rects.push_back({Vec3(-5, -4, 5.0), ex, ey, 10, 8, 1});                             // back wall
  s.rects.push_back({Vec3(-5, 1.2, 0.5), ex, ez, 10, 4.5, 2});                          // floor
  s.rects.push_back({Vec3(-2.2, -4, 0.8), Vec3(0.3, 0, 1).normalized(), ey, 5, 8, 3});  // side
  s.rects.push_back({Vec3(0.2, -0.5, 2.6), ex, ey, 0.9, 0.9, 4});  // box face (occluder)
  return s;
}

void RectScene::Render(const PinholeCamera& camera, const SE3& T_w_c, int supersample,
                       ImageF* image, ImageF* z_depth) const {
  image->Reset(camera.width, camera.height);
  z_depth->Reset(camera.width, camera.height);
  const Mat3 R = T_w_c.rotationMatrix();
  const Vec3 c = T_w_c.translation();
  // Returns the ray parameter (= z-depth, the camera ray has z = 1) and the intensity.
  auto cast = [&](double px, double py, float* intensity) {
    const Vec3 d = R * Vec3((px - camera.cx) / camera.fx, (py - camera.cy) / camera.fy, 1.0);
    double best = std::numeric_limits<double>::infinity();
    for (const TexturedRect& r : rects) {
      const Vec3 n = r.u_w.cross(r.v_w);
      const double dn = d.dot(n);
      if (std::abs(dn) < 1e-12) continue;
      const double t = (r.origin_w - c).dot(n) / dn;
      if (!(t > 1e-6) || t >= best) continue;
      const Vec3 p = c + t * d - r.origin_w;
      const double a = p.dot(r.u_w), b = p.dot(r.v_w);
      if (a < 0 || b < 0 || a > r.u_len || b > r.v_len) continue;
      best = t;
      *intensity = Texture(a, b, r.seed);
    }
    return std::isfinite(best) ? best : 0.0;
  };
  const int ss = supersample;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      float centre = 0;
      (*z_depth)(x, y) = static_cast<float>(cast(x, y, &centre));
      double sum = 0;
      for (int sy = 0; sy < ss; ++sy) {
        for (int sx = 0; sx < ss; ++sx) {
          float v = 0;
          cast(x + (sx + 0.5) / ss - 0.5, y + (sy + 0.5) / ss - 0.5, &v);
          sum += v;
        }
      }
      (*image)(x, y) = static_cast<float>(sum / (ss * ss));
    }
  }
}

PinholeCamera TestCamera(int width, int height) {
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.78 * width;
  c.cx = (width - 1) / 2.0;
  c.cy = (height - 1) / 2.0;
  return c;
}

SE3 SlowMotionPose(int k) {
  const double s = k;
  const Vec3 t(0.010 * s, 0.004 * s + 0.03 * std::sin(0.1 * s), 0.004 * s);
  const Vec3 omega(0.0006 * s, -0.0012 * s, 0.0004 * s);
  return SE3(SO3::Exp(omega), t);
}

}  // namespace rsslam::depth::testing
