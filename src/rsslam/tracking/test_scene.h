// Test-only fixture: a small ray-cast room (floor, ceiling, walls and two boxes) with smooth
// multi-scale procedural texture and exact depth, rendered with box-filter supersampling, plus
// the semi-dense inverse-depth map depth estimation would give (exact inverse depth at pixels
// with a strong gradient, small variance). Independent of sim/ so the tracker's tests stay
// small and fast.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/image/image.h"
#include "rsslam/map/depth_map.h"

namespace rsslam::testing {

class TestRoom {
 public:
  // `variant` changes the texture phases (an unrelated scene for loss tests).
  explicit TestRoom(int variant = 0) : variant_(variant) {}

  // Distance along the unit ray to the nearest surface (infinity on a miss).
  double Cast(const Vec3& o, const Vec3& d) const {
    double best = std::numeric_limits<double>::infinity();
    // Room: |x| < 2.5, −1.5 < y < 1.2 (y down), z < 5.5: inside of a box, far side hit.
    const Vec3 lo(-2.5, -1.5, -10.0), hi(2.5, 1.2, 5.5);
    for (int a = 0; a < 3; ++a) {
      if (d[a] > 1e-12) best = std::min(best, (hi[a] - o[a]) / d[a]);
      if (d[a] < -1e-12) best = std::min(best, (lo[a] - o[a]) / d[a]);
    }
    // Boxes (outside hits).
    const Vec3 boxes[2][2] = {{Vec3(-1.3, 0.2, 2.6), Vec3(-0.5, 1.2, 3.4)},
                              {Vec3(0.5, -0.6, 3.6), Vec3(1.4, 0.5, 4.3)}};
    for (const auto& box : boxes) {
      double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        const double inv = 1.0 / d[a];
        double ta = (box[0][a] - o[a]) * inv, tb = (box[1][a] - o[a]) * inv;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (t0 <= t1 && t0 > 0.0) best = std::min(best, t0);
    }
    return best;
  }

  // Smooth multi-scale texture in world coordinates, grey levels ~[20, 235].
  double Texture(const Vec3& p) const {
    static const double kDirs[8][3] = {{1, 0.3, 0.2},  {0.2, 1, -0.4}, {-0.5, 0.4, 1},
                                       {0.7, -0.7, 0.3}, {0.1, 0.6, 0.8}, {-0.8, -0.2, 0.5},
                                       {0.4, 0.9, -0.6}, {0.9, -0.3, -0.8}};
    static const double kFreq[8] = {0.9, 1.7, 2.6, 3.7, 5.3, 7.1, 9.4, 12.0};  // rad/m ×2π
    double s = 0.0;
    for (int k = 0; k < 8; ++k) {
      const double w = 2.0 * M_PI * kFreq[k];
      const double phase = 1.3 * k + 2.1 * variant_;
      const double arg = w * (kDirs[k][0] * p.x() + kDirs[k][1] * p.y() + kDirs[k][2] * p.z());
      s += std::tanh(1.5 * std::sin(arg + phase)) / (1.0 + 0.15 * k);
    }
    return 128.0 + 26.0 * s;
  }

  struct View {
    ImageF image;  // grey levels
    ImageF depth;  // z-depth (camera frame), 0 on a miss
  };

  View Render(const PinholeCamera& cam, const SE3& T_w_c, int supersample = 3) const {
    View v;
    v.image.Reset(cam.width, cam.height);
    v.depth.Reset(cam.width, cam.height);
    const Mat3 R = T_w_c.rotationMatrix();
    const Vec3 o = T_w_c.translation();
    for (int y = 0; y < cam.height; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        double sum = 0.0;
        for (int sy = 0; sy < supersample; ++sy) {
          for (int sx = 0; sx < supersample; ++sx) {
            const double u = x + (sx + 0.5) / supersample - 0.5;
            const double w = y + (sy + 0.5) / supersample - 0.5;
            const Vec3 d = (R * cam.Unproject({u, w})).normalized();
            const double t = Cast(o, d);
            sum += std::isfinite(t) ? Texture(o + t * d) : 0.0;
          }
        }
        v.image(x, y) = static_cast<float>(sum / (supersample * supersample));
        const Vec3 ray_c = cam.Unproject({double(x), double(y)});
        const double t = Cast(o, (R * ray_c).normalized());
        v.depth(x, y) = std::isfinite(t) ? static_cast<float>(t / ray_c.norm()) : 0.0f;
      }
    }
    return v;
  }

 private:
  int variant_;
};

// Semi-dense map as depth estimation would give it: exact inverse depth where the gradient
// magnitude exceeds `min_gradient`, variance (rel_sigma · idepth)².
inline DepthMap SemiDenseDepth(const ImageF& image, const ImageF& z_depth, float min_gradient,
                               float rel_sigma = 0.01f) {
  const ImageF mag = GradientMagnitude(image);
  DepthMap dm;
  dm.Reset(image.width(), image.height());
  for (int y = 1; y < image.height() - 1; ++y) {
    for (int x = 1; x < image.width() - 1; ++x) {
      const float z = z_depth(x, y);
      if (!(z > 0.0f) || mag(x, y) < min_gradient) continue;
      const int i = dm.index(x, y);
      dm.idepth[i] = 1.0f / z;
      dm.idepth_smoothed[i] = dm.idepth[i];
      dm.idepth_var[i] = (rel_sigma / z) * (rel_sigma / z);
      dm.valid[i] = 1;
    }
  }
  return dm;
}

// A small pinhole camera (~65° horizontal field of view).
inline PinholeCamera TestCamera(int width = 320, int height = 240) {
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 0.78 * width;
  c.cx = (width - 1) / 2.0;
  c.cy = (height - 1) / 2.0;
  return c;
}

}  // namespace rsslam::testing
