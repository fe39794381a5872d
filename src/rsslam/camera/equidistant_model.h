// Equidistant fisheye (Kannala–Brandt with four coefficients), as OpenCV's cv::fisheye, Kalibr's
// "equidistant" and DSO's "EquiDistant"/"KannalaBrandt": with θ = atan(|m|) the angle from the
// optical axis, θ_d = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸) and m_d = m θ_d / |m|.
// Rays are limited to θ < 90° (the normalised plane cannot represent more) and to the range
// where θ_d(θ) increases. Unproject inverts θ_d(θ) by 1-D Newton iteration.
#pragma once

#include "rsslam/camera/camera_model.h"

namespace rsslam {

class EquidistantModel : public CameraModel {
 public:
  explicit EquidistantModel(const CameraModelSpec& spec);
  Vec2 Distort(const Vec2& m, Mat2* d_md_d_m = nullptr) const override;
  std::optional<Vec2> Undistort(const Vec2& m_d) const override;

 private:
  double ThetaD(double theta) const;
  double DThetaDDTheta(double theta) const;
  double k1_, k2_, k3_, k4_;
  double max_theta_;
};

}  // namespace rsslam
