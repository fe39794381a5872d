#include "rsslam/camera/pinhole_model.h"

namespace rsslam {

PinholeModel::PinholeModel(const CameraModelSpec& spec) : CameraModel(spec) {}

Vec2 PinholeModel::Distort(const Vec2& m, Mat2* d_md_d_m) const {
  if (d_md_d_m) d_md_d_m->setIdentity();
  return m;
}

std::optional<Vec2> PinholeModel::Undistort(const Vec2& m_d) const { return m_d; }

}  // namespace rsslam
