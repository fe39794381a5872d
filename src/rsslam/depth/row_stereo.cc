#include "rsslam/depth/row_stereo.h"

#include <algorithm>
#include <cmath>

#include "rsslam/geometry/so3.h"

namespace rsslam::depth {

RowStereoGeometry RowStereoGeometry::Make(const PinholeCamera& camera, const RowMotion& motion,
                                          const KeyframeRowMotion& keyframe_rows,
                                          const StereoBrightness& brightness) {
  RowStereoGeometry g;
  g.rows_.reserve(camera.height);
  const Vec3 v = motion.velocity.head<3>(), w = motion.velocity.tail<3>();
  g.moving_ = !motion.timing.is_global_shutter() && !motion.velocity.isZero(0.0);
  for (int r = 0; r < camera.height; ++r) {
    const double tau = motion.timing.RowTime(0.0, r, camera.height);
    const SE3 T_kf_c = motion.T_kf_f * SE3(SO3::Exp(tau * w), tau * v);
    g.rows_.push_back(StereoGeometry::Make(camera, T_kf_c.Inverse()));
    g.rows_.back().brightness = brightness;
  }
  g.kf_moving_ = keyframe_rows.moving();
  if (g.kf_moving_) {
    const KeyframeRows kf(keyframe_rows, camera, camera);
    const Mat3 K = camera.K(), Kinv = camera.Kinv();
    g.kf_rows_.reserve(camera.height);
    for (int y = 0; y < camera.height; ++y) {
      const SE3 T = kf.RowPose(y);  // R1
      const Mat3 R = T.rotationMatrix();
      KeyframeRowCamera k;
      k.KRKinv = (K * R * Kinv).cast<float>();
      k.Rt = R.transpose().cast<float>();
      k.Kt = (K * T.translation()).cast<float>();
      k.t = T.translation().cast<float>();
      g.kf_rows_.push_back(k);
    }
  }
  return g;
}

int RowStereoGeometry::RowOf(int x, int y, float d) const {
  const int h = height();
  const Eigen::Vector3f p(static_cast<float>(x), static_cast<float>(y), 1.0f);
  auto row_of = [&](int r) {
    const StereoGeometry g = For(y, r);
    const Eigen::Vector3f q = g.KRKinv * p + d * g.Kt;
    if (!(q.z() > 0)) return r;  // behind this row's camera: no better guess
    const float v = std::clamp(q.y() / q.z(), 0.0f, static_cast<float>(h - 1));
    return static_cast<int>(v + 0.5f);  // nearest row (v ≥ 0)
  };
  int r = row_of(h / 2);
  for (int k = 0; k < 4; ++k) {
    const int next = row_of(r);
    if (next == r) break;
    r = next;
  }
  return r;
}

StereoStatus SearchEpipolarRows(const ImageF& kf_image, float gx, float gy,
                                const ImageF& frame_image, const RowStereoGeometry& geo, int x,
                                int y, float d_min, float d_max, float d_ref,
                                const StereoOptions& options, StereoObservation* obs,
                                int* searches) {
  int row = geo.moving() ? geo.RowOf(x, y, d_ref) : 0;
  const int max_searches = geo.moving() ? options.rows.row_max_searches : 1;
  StereoStatus status = StereoStatus::kNotUsable;
  int n = 0;
  while (n < max_searches) {
    status = SearchEpipolar(kf_image, gx, gy, frame_image, geo.For(y, row), x, y, d_min, d_max,
                            d_ref, options, obs);
    ++n;
    if (status != StereoStatus::kOk) break;
    const int match_row =
        static_cast<int>(std::clamp(obs->v, 0.0f, static_cast<float>(geo.height() - 1)) + 0.5f);
    if (std::abs(match_row - row) <= options.rows.row_tolerance) break;
    row = match_row;
  }
  if (searches != nullptr) *searches = n;
  return status;
}

}  // namespace rsslam::depth
