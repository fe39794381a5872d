#include "rsslam/camera/camera_model.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "rsslam/camera/equidistant_model.h"
#include "rsslam/camera/fov_model.h"
#include "rsslam/camera/pinhole_model.h"
#include "rsslam/camera/radtan_model.h"
#include "rsslam/util/error.h"

namespace rsslam {

std::string CameraModelTypeName(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinhole:
      return "pinhole";
    case CameraModelType::kRadTan:
      return "radtan";
    case CameraModelType::kFov:
      return "fov";
    case CameraModelType::kEquidistant:
      return "equidistant";
  }
  return "unknown";
}

std::optional<CameraModelType> CameraModelTypeFromName(const std::string& name) {
  for (CameraModelType t : {CameraModelType::kPinhole, CameraModelType::kRadTan,
                            CameraModelType::kFov, CameraModelType::kEquidistant}) {
    if (CameraModelTypeName(t) == name) return t;
  }
  return std::nullopt;
}

std::vector<int> AllowedDistortionCounts(CameraModelType type) {
  switch (type) {
    case CameraModelType::kPinhole:
      return {0};
    case CameraModelType::kRadTan:
      return {4, 5};
    case CameraModelType::kFov:
      return {1};
    case CameraModelType::kEquidistant:
      return {4};
  }
  return {};
}

std::string CameraModelSpec::Problem() const {
  PinholeCamera k;
  k.width = width;
  k.height = height;
  k.fx = fx;
  k.fy = fy;
  k.cx = cx;
  k.cy = cy;
  const std::string k_problem = k.Problem();
  if (!k_problem.empty()) return k_problem;
  if (width < 2 || height < 2) return "image size must be at least 2 x 2";
  if (static_cast<double>(width) * height > 1e8) return "image larger than 1e8 pixels";
  if (std::abs(cx) > 1e6 || std::abs(cy) > 1e6) return "principal point is absurdly far (>1e6 px)";
  const std::vector<int> counts = AllowedDistortionCounts(type);
  if (std::find(counts.begin(), counts.end(), static_cast<int>(distortion.size())) ==
      counts.end()) {
    std::ostringstream s;
    s << CameraModelTypeName(type) << " takes ";
    for (size_t i = 0; i < counts.size(); ++i) s << (i ? " or " : "") << counts[i];
    s << " distortion parameters, found " << distortion.size();
    return s.str();
  }
  for (double d : distortion) {
    if (!std::isfinite(d)) return "distortion parameters must be finite";
  }
  if (type == CameraModelType::kFov && !(distortion[0] >= 0.0 && distortion[0] < M_PI)) {
    return "FOV parameter omega must be in [0, pi) radians";
  }
  return "";
}

PinholeCamera CameraModel::pinhole() const {
  PinholeCamera k;
  k.width = spec_.width;
  k.height = spec_.height;
  k.fx = spec_.fx;
  k.fy = spec_.fy;
  k.cx = spec_.cx;
  k.cy = spec_.cy;
  return k;
}

std::optional<Vec2> CameraModel::Project(const Vec3& p_c, Mat23* d_px_d_p) const {
  if (!(p_c.z() > 0.0)) return std::nullopt;
  const double iz = 1.0 / p_c.z();
  const Vec2 m(p_c.x() * iz, p_c.y() * iz);
  if (!(m.norm() < max_radius_)) return std::nullopt;
  Mat2 d_md_d_m;
  const Vec2 md = Distort(m, d_px_d_p ? &d_md_d_m : nullptr);
  if (d_px_d_p) {
    Mat23 d_m_d_p;
    d_m_d_p << iz, 0, -m.x() * iz, 0, iz, -m.y() * iz;
    Mat2 f = Mat2::Zero();
    f(0, 0) = spec_.fx;
    f(1, 1) = spec_.fy;
    *d_px_d_p = f * d_md_d_m * d_m_d_p;
  }
  return Vec2(spec_.fx * md.x() + spec_.cx, spec_.fy * md.y() + spec_.cy);
}

std::optional<Vec3> CameraModel::Unproject(const Vec2& px, Mat32* d_ray_d_px) const {
  if (!px.allFinite()) return std::nullopt;
  const Vec2 md((px.x() - spec_.cx) / spec_.fx, (px.y() - spec_.cy) / spec_.fy);
  const std::optional<Vec2> m = Undistort(md);
  if (!m || !(m->norm() < max_radius_)) return std::nullopt;
  if (d_ray_d_px) {
    // Inverse function theorem: dm/dm_d = (dD/dm)^-1 at the solution.
    Mat2 d_md_d_m;
    Distort(*m, &d_md_d_m);
    Mat2 d_m_d_px = d_md_d_m.inverse();
    d_m_d_px.col(0) /= spec_.fx;
    d_m_d_px.col(1) /= spec_.fy;
    d_ray_d_px->topRows<2>() = d_m_d_px;
    d_ray_d_px->row(2).setZero();
  }
  return Vec3(m->x(), m->y(), 1.0);
}

std::optional<Vec2> CameraModel::Undistort(const Vec2& m_d) const {
  // Damped Newton on D(m) = m_d starting from m_d (exact for small distortion): a step that
  // does not reduce the residual is halved, so the iteration cannot run away at strong
  // distortion near the image corners.
  constexpr int kMaxIterations = 50;
  constexpr double kTolerance = 1e-14;  // normalised units: ~1e-11 px at f = 1000
  Vec2 m = m_d;
  Mat2 j;
  Vec2 res = Distort(m, &j) - m_d;
  for (int it = 0; it < kMaxIterations && res.squaredNorm() > kTolerance * kTolerance; ++it) {
    const double det = j.determinant();
    if (!(std::abs(det) > 1e-300)) return std::nullopt;
    const Vec2 step = j.inverse() * res;
    double scale = 1.0;
    Vec2 m_new;
    Mat2 j_new;
    Vec2 res_new;
    for (int half = 0; half < 30; ++half, scale *= 0.5) {
      m_new = m - scale * step;
      res_new = Distort(m_new, &j_new) - m_d;
      if (res_new.squaredNorm() < res.squaredNorm()) break;
    }
    if (!(res_new.squaredNorm() < res.squaredNorm())) break;
    m = m_new;
    j = j_new;
    res = res_new;
  }
  // Relative tolerance for far-out points (|m_d| up to tens): 1e-12 of the radius.
  if (!(res.norm() <= kTolerance + 1e-12 * m_d.norm())) return std::nullopt;
  if (!(m.norm() < max_radius_)) return std::nullopt;
  return m;
}

std::unique_ptr<CameraModel> MakeCameraModel(const CameraModelSpec& spec) {
  const std::string problem = spec.Problem();
  RSSLAM_CHECK_MSG(problem.empty(), problem);
  switch (spec.type) {
    case CameraModelType::kPinhole:
      return std::make_unique<PinholeModel>(spec);
    case CameraModelType::kRadTan:
      return std::make_unique<RadTanModel>(spec);
    case CameraModelType::kFov:
      return std::make_unique<FovModel>(spec);
    case CameraModelType::kEquidistant:
      return std::make_unique<EquidistantModel>(spec);
  }
  RSSLAM_CHECK(false);
  return nullptr;
}

}  // namespace rsslam
