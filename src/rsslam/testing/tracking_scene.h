// Test-only fixture: views of a simulator room with exact depth (sim/), plus the semi-dense
// inverse-depth map depth estimation would give (exact inverse depth at pixels with a strong
// gradient, small variance).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/image/image.h"
#include "rsslam/map/depth_map.h"
#include "rsslam/sim/sim.h"

namespace rsslam::testing {

// A room of the simulator (sim/: textured walls, boxes and panels, exact z-depth), seen from
// poses relative to the middle of its free space, so tests can place cameras near the identity.
class TestRoom {
 public:
  // `variant` picks another scene seed (an unrelated room for loss tests).
  explicit TestRoom(int variant = 0) {
    sim::SceneOptions o;
    o.seed = 11 + static_cast<uint64_t>(variant);
    o.texels_per_m = 120.0;  // enough texture for 320×240 views, cheap to build under ASan
    o.num_threads = 1;
    scene_ = sim::Scene::Build(o);
    const sim::SceneBounds& b = scene_.Bounds();
    T_w_origin_ = SE3(SO3(), 0.5 * (b.free_min_w + b.free_max_w));
  }

  struct View {
    ImageF image;  // grey levels
    ImageF depth;  // z-depth (camera frame), 0 on a miss
  };

  // `T_o_c`: camera pose relative to the room's origin (middle of the free space, looking +z).
  View Render(const PinholeCamera& cam, const SE3& T_o_c, int supersample = 2) const {
    sim::RenderOptions ro;
    ro.supersample = supersample;
    ro.num_threads = 1;
    const sim::Renderer renderer(scene_, cam, ro);
    sim::RenderedFrame f = renderer.RenderGlobalShutter(T_w_origin_ * T_o_c);
    return {std::move(f.image), std::move(f.depth)};
  }

 private:
  sim::Scene scene_;
  SE3 T_w_origin_;
};

// Semi-dense map as depth estimation would give it: exact inverse depth where the gradient
// magnitude exceeds `min_gradient`, variance (rel_sigma · idepth)². Pixels on an occlusion edge
// (3×3 depths differing by more than 5 %) are left out: their grey value mixes two surfaces and
// moves with the nearer one, so no single depth explains it (stereo cannot give one either).
inline DepthMap SemiDenseDepth(const ImageF& image, const ImageF& z_depth, float min_gradient,
                               float rel_sigma = 0.01f) {
  const ImageF mag = GradientMagnitude(image);
  DepthMap dm;
  dm.Reset(image.width(), image.height());
  auto on_depth_edge = [&](int x, int y, float z) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const float zn = z_depth(x + dx, y + dy);
        if (!(zn > 0.0f) || std::abs(zn - z) > 0.05f * z) return true;
      }
    }
    return false;
  };
  for (int y = 1; y < image.height() - 1; ++y) {
    for (int x = 1; x < image.width() - 1; ++x) {
      const float z = z_depth(x, y);
      if (!(z > 0.0f) || mag(x, y) < min_gradient || on_depth_edge(x, y, z)) continue;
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
  return PinholeCamera::Centred(width, height, 0.78 * width);
}

}  // namespace rsslam::testing
