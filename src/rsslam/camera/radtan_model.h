// Radial-tangential ("plumb bob") distortion exactly as OpenCV's cv::projectPoints with
// k1 k2 p1 p2 [k3]: with r² = x² + y², R = 1 + k1 r² + k2 r⁴ + k3 r⁶,
//   x_d = x R + 2 p1 x y + p2 (r² + 2x²),   y_d = y R + p1 (r² + 2y²) + 2 p2 x y.
// Valid only below the first radius where the radial profile r R(r²) stops increasing (beyond
// it, distant points fold back into the image). No closed-form inverse: Newton iteration.
#pragma once

#include "rsslam/camera/camera_model.h"

namespace rsslam {

class RadTanModel : public CameraModel {
 public:
  explicit RadTanModel(const CameraModelSpec& spec);
  Vec2 Distort(const Vec2& m, Mat2* d_md_d_m = nullptr) const override;

 private:
  double k1_, k2_, p1_, p2_, k3_;
};

}  // namespace rsslam
