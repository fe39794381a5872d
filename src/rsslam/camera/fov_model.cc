#include "rsslam/camera/fov_model.h"

#include <cmath>

namespace rsslam {
namespace {
// Below this ω the model is the pinhole camera to double precision.
constexpr double kPinholeOmega = 1e-9;
// Below this a·r (or ω·r_d) the series expansions replace expressions that cancel.
constexpr double kSeriesArgument = 1e-2;
}  // namespace

FovModel::FovModel(const CameraModelSpec& spec)
    : CameraModel(spec), omega_(spec.distortion[0]), a_(2.0 * std::tan(0.5 * spec.distortion[0])) {}

Vec2 FovModel::Distort(const Vec2& m, Mat2* d_md_d_m) const {
  if (omega_ < kPinholeOmega) {
    if (d_md_d_m) d_md_d_m->setIdentity();
    return m;
  }
  // m_d = g(r) m with g(r) = atan(a r) / (ω r); dm_d/dm = g I + (g'(r) / r) m mᵀ.
  const double r = m.norm();
  const double u = a_ * r;
  double g, gp_over_r;
  if (u < kSeriesArgument) {
    const double u2 = u * u;
    g = a_ / omega_ * (1.0 - u2 / 3.0 + u2 * u2 / 5.0);
    gp_over_r = a_ * a_ * a_ / omega_ * (-2.0 / 3.0 + 4.0 * u2 / 5.0 - 6.0 * u2 * u2 / 7.0);
  } else {
    const double at = std::atan(u);
    g = at / (omega_ * r);
    gp_over_r = (u / (1.0 + u * u) - at) / (omega_ * r * r * r);
  }
  if (d_md_d_m) *d_md_d_m = g * Mat2::Identity() + gp_over_r * m * m.transpose();
  return g * m;
}

std::optional<Vec2> FovModel::Undistort(const Vec2& m_d) const {
  if (omega_ < kPinholeOmega) return m_d;
  const double rd = m_d.norm();
  const double w = rd * omega_;
  if (!(w < 0.5 * M_PI - 1e-9)) return std::nullopt;
  double factor;  // r / r_d = tan(ω r_d) / (a r_d)
  if (w < kSeriesArgument) {
    const double w2 = w * w;
    factor = omega_ / a_ * (1.0 + w2 / 3.0 + 2.0 * w2 * w2 / 15.0);
  } else {
    factor = std::tan(w) / (a_ * rd);
  }
  return Vec2(factor * m_d);
}

}  // namespace rsslam
