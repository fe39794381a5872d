// Shared, small scenes for the sim unit tests (coarse textures keep them fast under ASan).
#pragma once

#include "rsslam/sim/sim.h"

namespace rsslam::sim::testing {

inline const Scene& SmallRoom() {
  static const Scene scene = [] {
    SceneOptions o;
    o.seed = 3;
    o.texels_per_m = 80.0;
    return Scene::Build(o);
  }();
  return scene;
}

inline const Scene& SmallBoxes() {
  static const Scene scene = [] {
    SceneOptions o;
    o.layout = SceneLayout::kBoxes;
    o.seed = 4;
    o.texels_per_m = 60.0;
    return Scene::Build(o);
  }();
  return scene;
}

// Same field of view as the default 640×480, f = 500 camera.
inline PinholeCamera SmallCamera(int width = 160, int height = 120) {
  PinholeCamera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = 500.0 * width / 640.0;
  c.cx = 0.5 * (width - 1);
  c.cy = 0.5 * (height - 1);
  return c;
}

}  // namespace rsslam::sim::testing
