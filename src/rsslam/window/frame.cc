#include "rsslam/window/frame.h"

#include "rsslam/image/gradient.h"

namespace rsslam::window {
namespace {

// (I, gx, gy) at pixel (x, y), the gradient as GradientAt gives it (one-sided at the border).
Eigen::Vector3f Texel(const ImageF& image, int x, int y) {
  Eigen::Vector3f t(image(x, y), 0.0f, 0.0f);
  GradientAt(image, x, y, &t[1], &t[2]);
  return t;
}

}  // namespace

Eigen::Vector3f GradientImage::Sample(double x, double y) const {
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  Eigen::Vector3f p00, p10, p01, p11;
  if (x0 >= 1 && y0 >= 1 && x0 + 2 < width() && y0 + 2 < height()) {
    // Inside: the 4×4 pixels around the cell, every difference a central one (GradientAt's
    // interior case, written out on the rows at hand).
    const float* r[4];
    for (int k = 0; k < 4; ++k) r[k] = image_.row(y0 - 1 + k) + x0;
    auto texel = [&](int dx, int dy) -> Eigen::Vector3f {
      const float* c = r[dy + 1] + dx;
      return {c[0], 0.5f * (c[1] - c[-1]), 0.5f * (r[dy + 2][dx] - r[dy][dx])};
    };
    p00 = texel(0, 0);
    p10 = texel(1, 0);
    p01 = texel(0, 1);
    p11 = texel(1, 1);
  } else {
    p00 = Texel(image_, x0, y0);
    p10 = Texel(image_, x0 + 1, y0);
    p01 = Texel(image_, x0, y0 + 1);
    p11 = Texel(image_, x0 + 1, y0 + 1);
  }
  Eigen::Vector3f out;
  for (int c = 0; c < 3; ++c) {
    const float top = p00[c] + fx * (p10[c] - p00[c]);
    const float bottom = p01[c] + fx * (p11[c] - p01[c]);
    out[c] = top + fy * (bottom - top);
  }
  return out;
}

}  // namespace rsslam::window
