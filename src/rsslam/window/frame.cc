#include "rsslam/window/frame.h"

#include <cmath>

namespace rsslam::window {

GradientImage::GradientImage(const ImageF& image)
    : width_(image.width()), height_(image.height()), igg_(3 * image.width() * image.height()) {
  for (int y = 0; y < height_; ++y) {
    const float* row = image.row(y);
    const float* up = image.row(y > 0 ? y - 1 : y);
    const float* down = image.row(y + 1 < height_ ? y + 1 : y);
    for (int x = 0; x < width_; ++x) {
      float* out = igg_.data() + 3 * (static_cast<size_t>(y) * width_ + x);
      const int xl = x > 0 ? x - 1 : x, xr = x + 1 < width_ ? x + 1 : x;
      out[0] = row[x];
      out[1] = (row[xr] - row[xl]) / static_cast<float>(xr - xl);
      out[2] = (down[x] - up[x]) /
               static_cast<float>((y + 1 < height_ ? y + 1 : y) - (y > 0 ? y - 1 : y));
    }
  }
}

}  // namespace rsslam::window
