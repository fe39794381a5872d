#include "rsslam/rs/rectifier.h"

#include <algorithm>
#include <cmath>

#include "rsslam/util/error.h"

namespace rsslam::rs {

void RectifierOptions::Check() const {
  if (!(plane_depth > 0) || !std::isfinite(plane_depth))
    throw InputError("", 0, "rectifier: plane_depth must be a positive finite number");
  if (fixed_point_iterations < 1 || fixed_point_iterations > 50)
    throw InputError("", 0, "rectifier: fixed_point_iterations must be in [1, 50]");
  if (grid_step_px < 1 || grid_step_px > 64)
    throw InputError("", 0, "rectifier: grid_step_px must be in [1, 64]");
}

RowWarp::RowWarp(const PinholeCamera& camera, const RollingShutterTiming& timing,
                 const IntraFrameMotion& motion, double t_first_row_s,
                 const RectifierOptions& options)
    : camera_(camera), options_(options) {
  options_.Check();
  RSSLAM_CHECK(camera.height > 1 && camera.width > 1);
  const Eigen::Matrix3d K = camera.K(), Kinv = camera.Kinv();
  // t_f is the time of the first EXPOSED row; with bottom-to-top readout that is the last image
  // row, and RowTime handles the order.
  const SE3 T_ref_f = motion.T_ref_c(t_first_row_s);
  const SE3 T_f_ref = T_ref_f.Inverse();
  H_row_f_.resize(camera.height);
  identity_ = true;
  const Eigen::RowVector3d e3(0, 0, 1);
  for (int r = 0; r < camera.height; ++r) {
    const double t_row = timing.RowTime(t_first_row_s, r, camera.height);
    const SE3 T_ref_row = motion.T_ref_c(t_row);
    const SE3 T_row_f = T_ref_row.Inverse() * T_ref_f;
    Eigen::Matrix3d M = T_row_f.rotationMatrix();
    if (options_.model == RectifyModel::kRotationTranslation) {
      M += T_row_f.translation() * e3 / options_.plane_depth;
    }
    H_row_f_[r] = K * M * Kinv;
    if ((T_f_ref * T_ref_row).Log().norm() > 1e-12) identity_ = false;
  }
}

Eigen::Vector3d RowWarp::MapToRow(const Eigen::Vector3d& x_h, double row) const {
  const int last = static_cast<int>(H_row_f_.size()) - 1;
  row = std::clamp(row, 0.0, static_cast<double>(last));
  const int r0 = std::min(static_cast<int>(row), last - 1);
  const double f = row - r0;
  return (1.0 - f) * (H_row_f_[r0] * x_h) + f * (H_row_f_[r0 + 1] * x_h);
}

Eigen::Vector2d RowWarp::SourcePixel(const Eigen::Vector2d& x_rectified) const {
  const Eigen::Vector3d x_h(x_rectified.x(), x_rectified.y(), 1.0);
  // Solve g(r) = row_of(H_r x) − r = 0. The first step is the plain fixed point from the
  // rectified row (exact without motion); then secant steps, which converge superlinearly
  // because g is almost linear in r over a frame.
  double r0 = x_rectified.y();
  Eigen::Vector2d y = MapToRow(x_h, r0).hnormalized();
  double g0 = y.y() - r0;
  double r1 = y.y();
  for (int i = 0; i < options_.fixed_point_iterations && std::abs(g0) > 1e-9; ++i) {
    y = MapToRow(x_h, r1).hnormalized();
    const double g1 = y.y() - r1;
    if (std::abs(g1) < 1e-9 || g1 == g0) break;
    const double r2 = r1 - g1 * (r1 - r0) / (g1 - g0);
    r0 = r1;
    g0 = g1;
    r1 = r2;
  }
  return y;
}

Eigen::Vector2d RowWarp::RectifiedPixel(const Eigen::Vector2d& y_rs) const {
  const Eigen::Vector3d y_h(y_rs.x(), y_rs.y(), 1.0);
  const double row = std::clamp(y_rs.y(), 0.0, static_cast<double>(H_row_f_.size() - 1));
  const int r0 = std::min(static_cast<int>(row), static_cast<int>(H_row_f_.size()) - 2);
  const double f = row - r0;
  const Eigen::Matrix3d H = (1.0 - f) * H_row_f_[r0] + f * H_row_f_[r0 + 1];
  return (H.inverse() * y_h).hnormalized();
}

void RectifyImage(const ImageF& rs_image, const RowWarp& warp, ImageF* rectified,
                  std::vector<uint8_t>* valid) {
  const int w = rs_image.width(), h = rs_image.height();
  RSSLAM_CHECK(w == warp.camera().width && h == warp.camera().height);
  rectified->Reset(w, h);
  if (valid) valid->assign(static_cast<size_t>(w) * h, 1);
  if (warp.IsIdentity()) {
    for (int y = 0; y < h; ++y) std::copy(rs_image.row(y), rs_image.row(y) + w, rectified->row(y));
    return;
  }
  // Exact inverse map on a coarse grid (including the last row and column).
  const int step = warp.options().grid_step_px;
  const int gw = (w - 1 + step - 1) / step + 1, gh = (h - 1 + step - 1) / step + 1;
  std::vector<float> gx(static_cast<size_t>(gw) * gh), gy(gx.size());
  for (int j = 0; j < gh; ++j) {
    const double py = std::min(j * step, h - 1);
    for (int i = 0; i < gw; ++i) {
      const double px = std::min(i * step, w - 1);
      const Eigen::Vector2d s = warp.SourcePixel({px, py});
      gx[j * gw + i] = static_cast<float>(s.x());
      gy[j * gw + i] = static_cast<float>(s.y());
    }
  }
  const float max_x = static_cast<float>(w - 1), max_y = static_cast<float>(h - 1);
  // Per output row: the grid interpolated to this row once, then linear along x.
  std::vector<float> row_sx(gw), row_sy(gw);
  for (int y = 0; y < h; ++y) {
    const int j0 = std::min(y / step, gh - 2);
    const float y0 = static_cast<float>(j0 * step);
    const float y1 = static_cast<float>(std::min((j0 + 1) * step, h - 1));
    const float fy = (y - y0) / (y1 - y0);
    for (int i = 0; i < gw; ++i) {
      const size_t a = static_cast<size_t>(j0) * gw + i;
      row_sx[i] = gx[a] + fy * (gx[a + gw] - gx[a]);
      row_sy[i] = gy[a] + fy * (gy[a + gw] - gy[a]);
    }
    float* out = rectified->row(y);
    uint8_t* valid_row = valid ? valid->data() + static_cast<size_t>(y) * w : nullptr;
    for (int i0 = 0; i0 + 1 < gw; ++i0) {
      const int xa = i0 * step, xb = std::min((i0 + 1) * step, w - 1);
      const float inv_len = 1.0f / static_cast<float>(xb - xa);
      const float dsx = (row_sx[i0 + 1] - row_sx[i0]) * inv_len;
      const float dsy = (row_sy[i0 + 1] - row_sy[i0]) * inv_len;
      const int x_end = (i0 + 2 == gw) ? xb + 1 : xb;
      for (int x = xa; x < x_end; ++x) {
        const float sx = row_sx[i0] + (x - xa) * dsx;
        const float sy = row_sy[i0] + (x - xa) * dsy;
        const bool inside = sx >= 0 && sy >= 0 && sx <= max_x && sy <= max_y;
        if (valid_row && !inside) valid_row[x] = 0;
        out[x] = rs_image.Bilinear(std::clamp(sx, 0.0f, max_x), std::clamp(sy, 0.0f, max_y));
      }
    }
  }
}

}  // namespace rsslam::rs
