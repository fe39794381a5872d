// Pinhole camera: the model every algorithm works in (distorted inputs are undistorted to a
// pinhole output camera first, see undistorter.h). Pixel (0, 0)'s centre is at (0, 0).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "rsslam/geometry/so3.h"

namespace rsslam {

struct PinholeCamera {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;

  // Square pixels, focal length `f_px`, principal point at the image centre ((w − 1) / 2, since
  // pixel (0, 0)'s centre is at (0, 0)): the simulator's cameras and the tests'.
  static PinholeCamera Centred(int width_px, int height_px, double f_px) {
    PinholeCamera c;
    c.width = width_px;
    c.height = height_px;
    c.fx = c.fy = f_px;
    c.cx = (width_px - 1) / 2.0;
    c.cy = (height_px - 1) / 2.0;
    return c;
  }

  Eigen::Matrix3d K() const {
    Eigen::Matrix3d k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
  Eigen::Matrix3d Kinv() const {
    Eigen::Matrix3d k;
    k << 1 / fx, 0, -cx / fx, 0, 1 / fy, -cy / fy, 0, 0, 1;
    return k;
  }

  // Camera point (z > 0) to pixel.
  Eigen::Vector2d Project(const Vec3& p_c) const {
    return {fx * p_c.x() / p_c.z() + cx, fy * p_c.y() / p_c.z() + cy};
  }
  // Pixel to the ray with z = 1.
  Vec3 Unproject(const Eigen::Vector2d& px) const {
    return {(px.x() - cx) / fx, (px.y() - cy) / fy, 1.0};
  }
  // d(pixel)/d(p_c).
  Eigen::Matrix<double, 2, 3> ProjectJacobian(const Vec3& p_c) const {
    const double iz = 1.0 / p_c.z();
    Eigen::Matrix<double, 2, 3> j;
    j << fx * iz, 0, -fx * p_c.x() * iz * iz, 0, fy * iz, -fy * p_c.y() * iz * iz;
    return j;
  }

  bool InImage(const Eigen::Vector2d& px, double border = 0.0) const {
    return px.x() >= border && px.y() >= border && px.x() <= width - 1 - border &&
           px.y() <= height - 1 - border;
  }

  // The camera of pyramid level `level` (2×2 averaging: level-l pixel x covers level-0 pixels
  // 2x and 2x+1, so x_0 = 2 x_l + 0.5).
  PinholeCamera AtLevel(int level) const {
    PinholeCamera c = *this;
    for (int l = 0; l < level; ++l) {
      c.width /= 2;
      c.height /= 2;
      c.fx *= 0.5;
      c.fy *= 0.5;
      c.cx = (c.cx + 0.5) * 0.5 - 0.5;
      c.cy = (c.cy + 0.5) * 0.5 - 0.5;
    }
    return c;
  }

  // Empty string if valid, else what is wrong (for InputError messages).
  std::string Problem() const {
    if (width <= 0 || height <= 0) return "image size must be positive";
    if (!(fx > 0) || !(fy > 0)) return "focal lengths must be positive";
    if (!(fx < 1e6) || !(fy < 1e6)) return "focal lengths are absurdly large (>1e6 px)";
    if (!std::isfinite(cx) || !std::isfinite(cy)) return "principal point must be finite";
    return "";
  }
};

}  // namespace rsslam
