#include "rsslam/camera/equidistant_model.h"

#include <algorithm>
#include <cmath>

namespace rsslam {
namespace {
constexpr double kSeriesRadius = 1e-3;  // below it, series replace cancelling expressions
}  // namespace

EquidistantModel::EquidistantModel(const CameraModelSpec& spec)
    : CameraModel(spec),
      k1_(spec.distortion[0]),
      k2_(spec.distortion[1]),
      k3_(spec.distortion[2]),
      k4_(spec.distortion[3]) {
  // |m| = 1000 is θ = 89.94°; dθ_d/dr has the sign of dθ_d/dθ.
  SetMaxRadiusFromDerivative([this](double r) { return DThetaDDTheta(std::atan(r)); }, 1000.0);
  max_theta_ = std::atan(max_radius_);
}

double EquidistantModel::ThetaD(double t) const {
  const double t2 = t * t;
  return t * (1.0 + t2 * (k1_ + t2 * (k2_ + t2 * (k3_ + t2 * k4_))));
}

double EquidistantModel::DThetaDDTheta(double t) const {
  const double t2 = t * t;
  return 1.0 + t2 * (3 * k1_ + t2 * (5 * k2_ + t2 * (7 * k3_ + t2 * 9 * k4_)));
}

Vec2 EquidistantModel::Distort(const Vec2& m, Mat2* d_md_d_m) const {
  // m_d = g(r) m, g = θ_d(atan r) / r;  dm_d/dm = g I + (g'(r) / r) m mᵀ.
  const double r = m.norm();
  double g, gp_over_r;
  if (r < kSeriesRadius) {
    g = 1.0 + (k1_ - 1.0 / 3.0) * r * r;
    gp_over_r = 2.0 * (k1_ - 1.0 / 3.0);
  } else {
    const double theta = std::atan(r);
    const double td = ThetaD(theta);
    g = td / r;
    gp_over_r = (DThetaDDTheta(theta) * r / (1.0 + r * r) - td) / (r * r * r);
  }
  if (d_md_d_m) *d_md_d_m = g * Mat2::Identity() + gp_over_r * m * m.transpose();
  return g * m;
}

std::optional<Vec2> EquidistantModel::Undistort(const Vec2& m_d) const {
  const double td = m_d.norm();
  if (td < 1e-300) return m_d;
  if (!(td < ThetaD(max_theta_))) return std::nullopt;
  double theta = std::min(td, max_theta_);
  for (int it = 0; it < 50; ++it) {
    const double res = ThetaD(theta) - td;
    if (std::abs(res) < 1e-15 * (1.0 + td)) break;
    theta = std::clamp(theta - res / DThetaDDTheta(theta), 0.0, max_theta_);
  }
  if (!(std::abs(ThetaD(theta) - td) < 1e-13 * (1.0 + td))) return std::nullopt;
  if (theta < kSeriesRadius) {
    // tan θ / θ_d → 1 + (1/3 − k1) θ² for small θ.
    return Vec2(m_d * (1.0 + (1.0 / 3.0 - k1_) * theta * theta));
  }
  return Vec2(m_d * (std::tan(theta) / td));
}

}  // namespace rsslam
