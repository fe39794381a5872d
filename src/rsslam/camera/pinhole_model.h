// The undistorted pinhole model behind the CameraModel interface (D = identity).
#pragma once

#include "rsslam/camera/camera_model.h"

namespace rsslam {

class PinholeModel : public CameraModel {
 public:
  explicit PinholeModel(const CameraModelSpec& spec);
  Vec2 Distort(const Vec2& m, Mat2* d_md_d_m = nullptr) const override;
  std::optional<Vec2> Undistort(const Vec2& m_d) const override;
};

}  // namespace rsslam
