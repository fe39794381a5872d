// Camera models: the intrinsic calibration of a real (possibly distorted) camera.
//
// Every model maps a camera point p_c = (x, y, z), z > 0, to the normalised plane m = (x/z, y/z),
// distorts it there, m_d = D(m), and applies the pinhole intrinsics: px = (fx m_d.x + cx,
// fy m_d.y + cy). The centre of pixel (0, 0) is at (0, 0) (as in pinhole.h and OpenCV).
// Models: pinhole (D = identity), radial-tangential (OpenCV k1 k2 p1 p2 [k3]), FOV / ATAN
// (Devernay–Faugeras ω, as PTAM, LSD-SLAM and DSO) and equidistant (Kannala–Brandt k1..k4, as
// OpenCV's fisheye module and Kalibr). Project and Unproject return std::nullopt outside the
// model's valid domain (behind the camera, beyond the radius where D stops being monotonic,
// or rays at or beyond 90° from the axis) and fill analytic Jacobians when asked.
// Unproject inverts D in closed form where one exists (pinhole, FOV), else by Newton iteration.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/geometry/so3.h"

namespace rsslam {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
using Mat23 = Eigen::Matrix<double, 2, 3>;
using Mat32 = Eigen::Matrix<double, 3, 2>;

enum class CameraModelType { kPinhole, kRadTan, kFov, kEquidistant };

// "pinhole", "radtan", "fov", "equidistant" (the project's calibration names).
std::string CameraModelTypeName(CameraModelType type);
// Inverse of CameraModelTypeName; std::nullopt for an unknown name.
std::optional<CameraModelType> CameraModelTypeFromName(const std::string& name);
// How many distortion parameters a model takes: pinhole {0}, radtan {4, 5}, fov {1},
// equidistant {4}.
std::vector<int> AllowedDistortionCounts(CameraModelType type);

// Everything needed to build a model (what calibration files contain).
struct CameraModelSpec {
  CameraModelType type = CameraModelType::kPinhole;
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels, pixel (0, 0)'s centre at (0, 0)
  std::vector<double> distortion;         // see AllowedDistortionCounts

  // Empty if usable, else what is wrong (for InputError messages): sizes (2 x 2 to 1e8 px), focal
  // lengths in (0, 1e6), finite values, the distortion count, ω in [0, π).
  std::string Problem() const;
};

class CameraModel {
 public:
  virtual ~CameraModel() = default;

  CameraModelType type() const { return spec_.type; }
  const CameraModelSpec& spec() const { return spec_; }
  int width() const { return spec_.width; }
  int height() const { return spec_.height; }
  // The model with its distortion removed (same K and size).
  PinholeCamera pinhole() const;

  // Camera point to pixel; d_px_d_p = d(pixel)/d(p_c).
  std::optional<Vec2> Project(const Vec3& p_c, Mat23* d_px_d_p = nullptr) const;
  // Pixel to the ray with z = 1; d_ray_d_px = d(ray)/d(pixel) (its last row is zero).
  std::optional<Vec3> Unproject(const Vec2& px, Mat32* d_ray_d_px = nullptr) const;

  // Normalised-plane distortion m_d = D(m) and its Jacobian dD/dm (no domain check).
  virtual Vec2 Distort(const Vec2& m, Mat2* d_md_d_m = nullptr) const = 0;
  // Solves D(m) = m_d; std::nullopt outside the domain or when the iteration does not converge.
  virtual std::optional<Vec2> Undistort(const Vec2& m_d) const;

  // Largest undistorted normalised radius |m| the model accepts (D is monotonic below it).
  double max_radius() const { return max_radius_; }

  bool InImage(const Vec2& px, double border = 0.0) const {
    return px.x() >= border && px.y() >= border && px.x() <= width() - 1 - border &&
           px.y() <= height() - 1 - border;
  }

 protected:
  explicit CameraModel(CameraModelSpec spec) : spec_(std::move(spec)) {}
  // Sets max_radius_ to the first radius (≤ limit) where d(r_d)/dr ≤ 0 for the radial profile
  // r_d(r) (found by scanning and bisection); `limit` when it stays monotonic.
  template <typename RadialDerivative>
  void SetMaxRadiusFromDerivative(RadialDerivative dr_d_dr, double limit);

  CameraModelSpec spec_;
  double max_radius_ = 1e12;
};

// Builds the model of `spec`; spec.Problem() must be empty (parsers check it first and report
// the problem as an InputError).
std::unique_ptr<CameraModel> MakeCameraModel(const CameraModelSpec& spec);

template <typename RadialDerivative>
void CameraModel::SetMaxRadiusFromDerivative(RadialDerivative dr_d_dr, double limit) {
  const double step = 1e-3;
  double prev = 0.0;
  for (double r = step; r <= limit; r += step) {
    if (dr_d_dr(r) <= 0.0) {
      double lo = prev, hi = r;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (dr_d_dr(mid) > 0.0 ? lo : hi) = mid;
      }
      max_radius_ = lo;
      return;
    }
    prev = r;
  }
  max_radius_ = limit;
}

}  // namespace rsslam
