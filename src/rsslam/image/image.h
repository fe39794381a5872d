// Float grey images: the one image type the algorithms see (cv::Mat only at the edges, io/).
//
// Rows are padded to a multiple of 8 floats so every row starts 32-byte aligned relative to the
// buffer (the hot loops vectorise over rows). Pixel (x, y) is column x, row y; the centre of
// pixel (0, 0) is at coordinate (0, 0) (the convention of OpenCV's pinhole model).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "rsslam/util/error.h"

namespace rsslam {

class ImageF {
 public:
  ImageF() = default;
  ImageF(int width, int height, float fill = 0.0f) { Reset(width, height, fill); }

  void Reset(int width, int height, float fill = 0.0f) {
    RSSLAM_CHECK(width >= 0 && height >= 0);
    width_ = width;
    height_ = height;
    stride_ = (width + 7) / 8 * 8;
    data_.assign(static_cast<size_t>(stride_) * height, fill);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  int stride() const { return stride_; }
  bool empty() const { return width_ == 0 || height_ == 0; }
  bool SameSize(const ImageF& o) const { return width_ == o.width_ && height_ == o.height_; }

  float* row(int y) { return data_.data() + static_cast<size_t>(y) * stride_; }
  const float* row(int y) const { return data_.data() + static_cast<size_t>(y) * stride_; }
  float& operator()(int x, int y) { return row(y)[x]; }
  float operator()(int x, int y) const { return row(y)[x]; }

  bool InBounds(double x, double y, double border = 0.0) const {
    return x >= border && y >= border && x <= width_ - 1 - border && y <= height_ - 1 - border;
  }

  // Bilinear interpolation; the caller guarantees 0 ≤ x ≤ w−1, 0 ≤ y ≤ h−1.
  float Bilinear(float x, float y) const {
    int ix = static_cast<int>(x), iy = static_cast<int>(y);
    if (ix >= width_ - 1) ix = width_ - 2;
    if (iy >= height_ - 1) iy = height_ - 2;
    const float fx = x - ix, fy = y - iy;
    const float* r0 = row(iy) + ix;
    const float* r1 = r0 + stride_;
    return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
  }

  // Bicubic (Catmull–Rom, a = −1/2) interpolation over the 4 × 4 neighbours, the border rows and
  // columns repeated; the caller guarantees 0 ≤ x ≤ w−1, 0 ≤ y ≤ h−1. Exact for quadratics and,
  // unlike bilinear interpolation, hardly attenuates the image's fine detail: resampling at
  // half-pixel offsets blurs a bilinear result by a [½ ½] kernel per axis.
  float Bicubic(float x, float y) const {
    int ix = static_cast<int>(x), iy = static_cast<int>(y);
    if (ix >= width_ - 1) ix = width_ - 2;
    if (iy >= height_ - 1) iy = height_ - 2;
    const float fx = x - ix, fy = y - iy;
    float wx[4], wy[4];
    CatmullRomWeights(fx, wx);
    CatmullRomWeights(fy, wy);
    float sum = 0.0f;
    for (int j = 0; j < 4; ++j) {
      const int yy = std::min(std::max(iy - 1 + j, 0), height_ - 1);
      const float* r = row(yy);
      float acc = 0.0f;
      if (ix >= 1 && ix + 2 <= width_ - 1) {
        const float* p = r + ix - 1;
        acc = wx[0] * p[0] + wx[1] * p[1] + wx[2] * p[2] + wx[3] * p[3];
      } else {
        for (int i = 0; i < 4; ++i) acc += wx[i] * r[std::min(std::max(ix - 1 + i, 0), width_ - 1)];
      }
      sum += wy[j] * acc;
    }
    return sum;
  }

 private:
  // Catmull–Rom weights of the samples at −1, 0, 1, 2 for a position t ∈ [0, 1].
  static void CatmullRomWeights(float t, float w[4]) {
    const float t2 = t * t, t3 = t2 * t;
    w[0] = 0.5f * (-t3 + 2.0f * t2 - t);
    w[1] = 0.5f * (3.0f * t3 - 5.0f * t2 + 2.0f);
    w[2] = 0.5f * (-3.0f * t3 + 4.0f * t2 + t);
    w[3] = 0.5f * (t3 - t2);
  }

  int width_ = 0, height_ = 0, stride_ = 0;
  std::vector<float, Eigen::aligned_allocator<float>> data_;
};

// Half-size image by 2×2 box averaging (odd trailing row/column dropped), as LSD-SLAM's pyramid.
// Pixel centres: level-l pixel (x, y) covers level-0 pixels 2x..2x+1, i.e. x_0 = 2 x_l + 0.5.
ImageF Downsample2x2(const ImageF& in);

// Central-difference gradients (one-sided at the border), in intensity units per pixel.
void Gradients(const ImageF& in, ImageF* gx, ImageF* gy);

// Gradient magnitude image.
ImageF GradientMagnitude(const ImageF& in);

// An image pyramid: level 0 is the input, level l has size ⌊w/2^l⌋ × ⌊h/2^l⌋.
struct ImagePyramid {
  std::vector<ImageF> levels;
  static ImagePyramid Build(const ImageF& level0, int num_levels);
};

}  // namespace rsslam
