// Test-only fixture: a few textured rectangles (a back wall, a floor, a slanted side wall and a
// box face in front) with analytic depth, rendered by ray casting. The texture is multi-scale
// smooth value noise (periods 8 cm .. 64 cm), so images are band-limited and stereo is well posed.
#pragma once

#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/image/image.h"

namespace rsslam::depth::testing {

struct TexturedRect {
  Vec3 origin_w;  // a corner
  Vec3 u_w, v_w;  // unit in-plane axes
  double u_len, v_len;
  unsigned seed;
};

struct RectScene {
  std::vector<TexturedRect> rects;
  static RectScene Default();
  // Image (grey, [0, 255], supersample² samples per pixel) and z-depth (0 on a miss) at T_w_c.
  void Render(const PinholeCamera& camera, const SE3& T_w_c, int supersample, ImageF* image,
              ImageF* z_depth) const;
};

PinholeCamera TestCamera(int width, int height);

// Slow hand-held-like motion: frame k of a smooth sideways/up/forward drift with a slight turn.
SE3 SlowMotionPose(int k);

}  // namespace rsslam::depth::testing
