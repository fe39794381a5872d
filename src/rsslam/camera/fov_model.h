// FOV / ATAN distortion (Devernay & Faugeras 2001), as PTAM, LSD-SLAM, DSO and Kalibr's "fov":
// with r = |m| and a = 2 tan(ω/2),  r_d = atan(a r) / ω,  m_d = m r_d / r.
// ω = 0 is the pinhole limit. The inverse is closed form, r = tan(r_d ω) / a, defined for
// r_d ω < π/2 (beyond that the distorted radius corresponds to no ray in front of the camera).
#pragma once

#include "rsslam/camera/camera_model.h"

namespace rsslam {

class FovModel : public CameraModel {
 public:
  explicit FovModel(const CameraModelSpec& spec);
  Vec2 Distort(const Vec2& m, Mat2* d_md_d_m = nullptr) const override;
  std::optional<Vec2> Undistort(const Vec2& m_d) const override;

 private:
  double omega_;
  double a_;  // 2 tan(ω/2)
};

}  // namespace rsslam
