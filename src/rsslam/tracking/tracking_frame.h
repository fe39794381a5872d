// The new-frame side of direct image alignment: per pyramid level, grey value and gradient
// interleaved per pixel, so one bilinear lookup reads 4 × 16 contiguous bytes (LSD-SLAM's
// layout). Levels below `first_level` are left empty (not needed when tracking stops above).
#pragma once

#include <cstddef>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/image/image.h"
#include "rsslam/map/frame.h"
#include "rsslam/tracking/aligned.h"

namespace rsslam {

struct TrackingFrameLevel {
  PinholeCamera camera;
  int width = 0, height = 0;
  // (I, ∂I/∂x, ∂I/∂y, 0) of pixel (x, y) at [4 (y width + x)]; gradients are central
  // differences in grey levels per pixel (one-sided at the border, as Gradients()).
  AlignedFloats igg;

  bool empty() const { return igg.empty(); }
  // Bilinear (I, gx, gy) at (u, v); the caller guarantees 0 ≤ u < width−1, 0 ≤ v < height−1.
  void Sample(float u, float v, float out[3]) const {
    const int ix = static_cast<int>(u), iy = static_cast<int>(v);
    const float fx = u - ix, fy = v - iy;
    const float w00 = (1 - fx) * (1 - fy), w01 = fx * (1 - fy), w10 = (1 - fx) * fy, w11 = fx * fy;
    const float* p = igg.data() + 4 * (static_cast<size_t>(iy) * width + ix);
    const float* q = p + 4 * static_cast<size_t>(width);
    for (int k = 0; k < 3; ++k) out[k] = w00 * p[k] + w01 * p[4 + k] + w10 * q[k] + w11 * q[4 + k];
  }
};

class TrackingFrame {
 public:
  // `image` must match `camera`'s size (InputError otherwise).
  static TrackingFrame Build(const ImageF& image, const PinholeCamera& camera, int num_levels,
                             int first_level = 0);

  // From a map Frame's pyramid and gradients (no recomputation); levels beyond the frame's
  // pyramid are not created.
  static TrackingFrame Build(const Frame& frame, int first_level = 0);

  int num_levels() const { return static_cast<int>(levels_.size()); }
  const TrackingFrameLevel& level(int l) const { return levels_.at(l); }
  size_t MemoryBytes() const;

 private:
  std::vector<TrackingFrameLevel> levels_;
};

}  // namespace rsslam
