#include "rsslam/camera/radtan_model.h"

namespace rsslam {

RadTanModel::RadTanModel(const CameraModelSpec& spec)
    : CameraModel(spec),
      k1_(spec.distortion[0]),
      k2_(spec.distortion[1]),
      p1_(spec.distortion[2]),
      p2_(spec.distortion[3]),
      k3_(spec.distortion.size() > 4 ? spec.distortion[4] : 0.0) {
  // d(r R(r²))/dr = 1 + 3 k1 r² + 5 k2 r⁴ + 7 k3 r⁶; |m| = 20 is 87° off axis.
  SetMaxRadiusFromDerivative(
      [this](double r) {
        const double r2 = r * r;
        return 1.0 + r2 * (3 * k1_ + r2 * (5 * k2_ + r2 * 7 * k3_));
      },
      20.0);
}

Vec2 RadTanModel::Distort(const Vec2& m, Mat2* d_md_d_m) const {
  const double x = m.x(), y = m.y();
  const double x2 = x * x, y2 = y * y, xy = x * y, r2 = x2 + y2;
  const double radial = 1.0 + r2 * (k1_ + r2 * (k2_ + r2 * k3_));
  const Vec2 md(x * radial + 2 * p1_ * xy + p2_ * (r2 + 2 * x2),
                y * radial + p1_ * (r2 + 2 * y2) + 2 * p2_ * xy);
  if (d_md_d_m) {
    const double d_radial_d_r2 = k1_ + r2 * (2 * k2_ + r2 * 3 * k3_);
    (*d_md_d_m)(0, 0) = radial + 2 * x2 * d_radial_d_r2 + 2 * p1_ * y + 6 * p2_ * x;
    (*d_md_d_m)(0, 1) = 2 * xy * d_radial_d_r2 + 2 * p1_ * x + 2 * p2_ * y;
    (*d_md_d_m)(1, 0) = 2 * xy * d_radial_d_r2 + 2 * p1_ * x + 2 * p2_ * y;
    (*d_md_d_m)(1, 1) = radial + 2 * y2 * d_radial_d_r2 + 6 * p1_ * y + 2 * p2_ * x;
  }
  return md;
}

}  // namespace rsslam
