// Per-keyframe semi-dense inverse-depth map (data only; depth/ fills it, tracking/ reads it).
// Inverse depth is in the keyframe's own scale (normalised to mean 1 when a keyframe is made).
#pragma once

#include <cstdint>
#include <vector>

namespace rsslam {

struct DepthMap {
  int width = 0, height = 0;
  std::vector<float> idepth;      // inverse depth per pixel; meaningful where valid[i] != 0
  std::vector<float> idepth_var;  // its variance
  std::vector<uint8_t> valid;     // 1 where the pixel carries a usable estimate

  void Reset(int w, int h) {
    width = w;
    height = h;
    idepth.assign(static_cast<size_t>(w) * h, 0.0f);
    idepth_var.assign(static_cast<size_t>(w) * h, 0.0f);
    valid.assign(static_cast<size_t>(w) * h, 0);
  }
  int index(int x, int y) const { return y * width + x; }
};

}  // namespace rsslam
