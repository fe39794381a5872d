// The window's variables and data (window.h): keyframes with their pose, velocity over the readout
// and affine brightness, and points hosted in one keyframe with one inverse depth.
//
// Units: the window's own frame W and length unit. A keyframe's inverse depths are in its own
// units; `scale` turns them into window units (lengths × scale, S_W_k's scale, fixed while the
// keyframe is in the window), so the window is plain SE(3) with metric inverse depths.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <vector>

#include "rsslam/geometry/se3.h"
#include "rsslam/image/image.h"

namespace rsslam::window {

// Per keyframe: pose increment ξ (right-multiplied, translation first), velocity ν = (v, ω) and
// the affine pair (a, b); the blocks of the normal equations follow this order.
inline constexpr int kFrameDim = 14;
inline constexpr int kPoseDims = 0, kVelocityDims = 6, kAffineDims = 12;
using VecF = Eigen::Matrix<double, kFrameDim, 1>;
using MatF = Eigen::Matrix<double, kFrameDim, kFrameDim>;

// DSO's 8-pixel residual pattern around a point: a diamond of radius 2.
inline constexpr int kPatternSize = 8;
inline constexpr int kPattern[kPatternSize][2] = {{0, -2}, {-1, -1}, {1, -1}, {-2, 0},
                                                  {0, 0},  {2, 0},   {-1, 1}, {0, 2}};
inline constexpr int kPatternRadius = 2;

// A grey image whose lookups give its central-difference gradient too, computed from the 4×4
// pixels around each lookup rather than stored: a third of the memory (the window keeps 8 of
// them, 1.2 MB each at 640×480), and the same values as stored gradients would give.
class GradientImage {
 public:
  GradientImage() = default;
  explicit GradientImage(const ImageF& image) : image_(image) {}
  const ImageF& image() const { return image_; }
  int width() const { return image_.width(); }
  int height() const { return image_.height(); }
  // Bilinear (I, gx, gy) at (x, y); the caller keeps 0 <= x < w - 1, 0 <= y < h - 1.
  Eigen::Vector3f Sample(double x, double y) const;
  // Asks the cache for the rows Sample(x, y) reads: a pattern's lookups are scattered over rows,
  // and issued together their misses overlap instead of following one another.
  void Prefetch(double x, double y) const {
    const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
    for (int r = std::max(y0 - 1, 0); r <= std::min(y0 + 2, height() - 1); ++r) {
      const float* row = image_.row(r);
      __builtin_prefetch(row + std::max(x0 - 1, 0));
      __builtin_prefetch(row + std::min(x0 + 2, width() - 1));
    }
  }
  // Whether (x, y) leaves room for bilinear lookups of a pattern around it.
  bool Inside(double x, double y, int margin) const {
    return x >= margin && y >= margin && x < width() - 1 - margin && y < height() - 1 - margin;
  }

 private:
  ImageF image_;
};

struct WindowFrame {
  int id = -1;                   // the system's keyframe id
  double t_s = 0;                // first-row time
  SE3 T_W_k;                     // camera (first row) to window frame, window units
  double scale = 1;              // keyframe units → window units
  Vec6 velocity = Vec6::Zero();  // (v, ω) in the first-row camera, window units / s
  double a = 0, b = 0;           // brightness: I ≈ e^(a_t − a_h) (I_h − b_h) + b_t
  // First-estimate Jacobians: once the marginalisation prior touches the frame, Jacobians are
  // evaluated at this state, so the prior and the live residuals agree on the gauge.
  bool fej = false;
  SE3 T_W_k_fej;
  Vec6 velocity_fej = Vec6::Zero();
  double a_fej = 0, b_fej = 0;
  GradientImage image;
};

struct WindowPoint {
  int host = 0;         // index into the window's frames
  double u = 0, v = 0;  // host pixel of the pattern's centre (level 0)
  float host_intensity[kPatternSize] = {};
  float gradient_weight[kPatternSize] = {};   // c² / (c² + |∇I_host|²)
  double idepth = 1;                          // window units, in the host's metric frame
  double idepth_prior = 1, prior_weight = 0;  // the depth filter's estimate and its weight
  uint64_t target_mask = ~uint64_t{0};        // frames (by window index) it may be observed in
};

}  // namespace rsslam::window
