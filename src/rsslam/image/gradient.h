// Image gradients computed where they are needed instead of stored: a keyframe keeps no gradient
// images (2 × 1.2 MB at 640 × 480 for level 0 alone), nor does a window frame. The values are
// bit-identical to Gradients() (central differences, one-sided at the border).
#pragma once

#include "rsslam/image/image.h"

namespace rsslam {

// Gradient of `im` at (x, y), exactly as Gradients(im, &gx, &gy) would store it.
inline void GradientAt(const ImageF& im, int x, int y, float* gx, float* gy) {
  const int w = im.width(), h = im.height();
  if (w < 2 || h < 2) {
    *gx = *gy = 0.0f;
    return;
  }
  const float* r = im.row(y);
  if (x == 0) {
    *gx = r[1] - r[0];
  } else if (x == w - 1) {
    *gx = r[w - 1] - r[w - 2];
  } else {
    *gx = 0.5f * (r[x + 1] - r[x - 1]);
  }
  const float* up = im.row(y > 0 ? y - 1 : y);
  const float* dn = im.row(y < h - 1 ? y + 1 : y);
  const float yscale = (y > 0 && y < h - 1) ? 0.5f : 1.0f;
  *gy = yscale * (dn[x] - up[x]);
}

// |∇I|² at (x, y).
inline float GradientNorm2At(const ImageF& im, int x, int y) {
  float gx, gy;
  GradientAt(im, x, y, &gx, &gy);
  return gx * gx + gy * gy;
}

}  // namespace rsslam
