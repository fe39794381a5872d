#include "rsslam/rs/rectifier.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include "rsslam/image/sample.h"
#include "rsslam/util/error.h"
#include "rsslam/util/simd.h"

namespace rsslam::rs {

void RectifierOptions::Check() const { CheckOptionRanges(*this, "rectifier."); }

RectifyGrid RectifyGrid::For(int width, int height, int step_px) {
  RSSLAM_CHECK(width > 1 && height > 1 && step_px >= 1);
  RectifyGrid g;
  g.width = width;
  g.height = height;
  g.step_px = step_px;
  g.nodes_x = (width - 1 + step_px - 1) / step_px + 1;
  g.nodes_y = (height - 1 + step_px - 1) / step_px + 1;
  return g;
}

RowWarp::RowWarp(const PinholeCamera& camera, const RollingShutterTiming& timing,
                 const IntraFrameMotion& motion, double t_first_row_s,
                 const RectifierOptions& options, InverseDepthGrid idepth)
    : RowWarp(
          camera, timing, [&motion](double t) { return motion.T_ref_c(t); }, t_first_row_s, options,
          std::move(idepth)) {}

RowWarp::RowWarp(const PinholeCamera& camera, const RollingShutterTiming& timing,
                 const std::function<SE3(double)>& T_ref_c_at, double t_first_row_s,
                 const RectifierOptions& options, InverseDepthGrid idepth)
    : camera_(camera), options_(options) {
  options_.Check();
  RSSLAM_CHECK(camera.height > 1 && camera.width > 1);
  const bool translation = options_.model == RectifyModel::kRotationTranslation;
  plane_idepth_ = translation ? 1.0 / options_.plane_depth : 0.0;
  if (translation && !idepth.empty()) {
    RSSLAM_CHECK(idepth.grid ==
                 RectifyGrid::For(camera.width, camera.height, options_.grid_step_px));
    RSSLAM_CHECK(idepth.idepth.size() == idepth.grid.size());
    idepth_ = std::move(idepth);
  }
  const Eigen::Matrix3d K = camera.K(), Kinv = camera.Kinv();
  // t_f is the time of the first EXPOSED row; with bottom-to-top readout that is the last image
  // row, and RowTime handles the order.
  const SE3 T_ref_f = T_ref_c_at(t_first_row_s);
  const SE3 T_f_ref = T_ref_f.Inverse();
  A_row_f_.resize(camera.height);
  b_row_f_.resize(camera.height);
  identity_ = true;
  for (int r = 0; r < camera.height; ++r) {
    const double t_row = timing.RowTime(t_first_row_s, r, camera.height);
    const SE3 T_ref_row = T_ref_c_at(t_row);
    const SE3 T_row_f = T_ref_row.Inverse() * T_ref_f;
    A_row_f_[r] = K * T_row_f.rotationMatrix() * Kinv;
    b_row_f_[r] =
        translation ? Eigen::Vector3d(K * T_row_f.translation()) : Eigen::Vector3d::Zero();
    if ((T_f_ref * T_ref_row).Log().norm() > 1e-12) identity_ = false;
  }
}

double RowWarp::NodeInverseDepth(int i, int j) const {
  return idepth_.empty() ? plane_idepth_ : idepth_.at(i, j);
}

Eigen::Vector3d RowWarp::MapToRow(const Eigen::Vector3d& x_h, double idepth, double row) const {
  const int last = static_cast<int>(A_row_f_.size()) - 1;
  row = std::clamp(row, 0.0, static_cast<double>(last));
  const int r0 = std::min(static_cast<int>(row), last - 1);
  const double f = row - r0;
  return (1.0 - f) * (A_row_f_[r0] * x_h + idepth * b_row_f_[r0]) +
         f * (A_row_f_[r0 + 1] * x_h + idepth * b_row_f_[r0 + 1]);
}

Eigen::Vector2d RowWarp::SourcePixel(const Eigen::Vector2d& x_rectified) const {
  return SourcePixel(x_rectified, plane_idepth_);
}

Eigen::Vector2d RowWarp::SourcePixel(const Eigen::Vector2d& x_rectified, double idepth) const {
  if (options_.model == RectifyModel::kRotation) idepth = 0.0;
  const Eigen::Vector3d x_h(x_rectified.x(), x_rectified.y(), 1.0);
  // Solve g(r) = row_of(A_r x + ρ b_r) − r = 0. The first step is the plain fixed point from the
  // rectified row (exact without motion); then secant steps, which converge superlinearly
  // because g is almost linear in r over a frame.
  double r0 = x_rectified.y();
  Eigen::Vector2d y = MapToRow(x_h, idepth, r0).hnormalized();
  double g0 = y.y() - r0;
  double r1 = y.y();
  for (int i = 0; i < options_.fixed_point_iterations && std::abs(g0) > 1e-9; ++i) {
    y = MapToRow(x_h, idepth, r1).hnormalized();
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
  return RectifiedPixel(y_rs, plane_idepth_);
}

Eigen::Vector2d RowWarp::RectifiedPixel(const Eigen::Vector2d& y_rs, double idepth) const {
  if (options_.model == RectifyModel::kRotation) idepth = 0.0;
  const Eigen::Vector3d y_h(y_rs.x(), y_rs.y(), 1.0);
  const int n = static_cast<int>(A_row_f_.size());
  const double row = std::clamp(y_rs.y(), 0.0, static_cast<double>(n - 1));
  const int r0 = std::min(static_cast<int>(row), n - 2);
  const double f = row - r0;
  const Eigen::Matrix3d A = (1.0 - f) * A_row_f_[r0] + f * A_row_f_[r0 + 1];
  const Eigen::Vector3d b = (1.0 - f) * b_row_f_[r0] + f * b_row_f_[r0 + 1];
  // λ y = A x + ρ b with x = (x₁, x₂, 1): x = λ u − ρ v (u = A⁻¹ y, v = A⁻¹ b), and x₃ = 1 gives λ.
  const Eigen::Matrix3d A_inv = A.inverse();
  const Eigen::Vector3d u = A_inv * y_h, v = A_inv * b;
  const double lambda = (1.0 + idepth * v.z()) / u.z();
  return lambda * u.head<2>() - idepth * v.head<2>();
}

namespace {

using simd::F8;

// out[k] = a + k·d for k < n, 8 at a time (GCC/Clang vector extensions), each as the plain loop
// computes it: float(k) · d, then + a, no fused multiply-add.
void FillLinear(float a, float d, int n, float* out) {
  const F8 lane = {0, 1, 2, 3, 4, 5, 6, 7};
  int k = 0;
  for (; k + 8 <= n; k += 8) {
    const F8 v = (lane + static_cast<float>(k)) * d + a;
    std::memcpy(out + k, &v, sizeof v);
  }
  for (; k < n; ++k) out[k] = static_cast<float>(k) * d + a;
}

// The bicubic counterpart of SampleBilinearClamped, one pixel at a time.
void SampleBicubicRow(const ImageF& image, const float* x, const float* y, float* out,
                      uint8_t* inside) {
  const float max_x = static_cast<float>(image.width() - 1);
  const float max_y = static_cast<float>(image.height() - 1);
  for (int k = 0; k < image.width(); ++k) {
    if (inside) inside[k] = x[k] >= 0 && y[k] >= 0 && x[k] <= max_x && y[k] <= max_y;
    out[k] = image.Bicubic(std::clamp(x[k], 0.0f, max_x), std::clamp(y[k], 0.0f, max_y));
  }
}

// The exact inverse map on a coarse grid (including the last row and column): node (i, j)'s
// source pixel at (*gx, *gy)[j · nodes_x + i].
void SourceGrid(const RowWarp& warp, const RectifyGrid& grid, std::vector<float>* gx,
                std::vector<float>* gy) {
  gx->resize(grid.size());
  gy->resize(grid.size());
  for (int j = 0; j < grid.nodes_y; ++j) {
    const double py = grid.NodeY(j);
    for (int i = 0; i < grid.nodes_x; ++i) {
      const Eigen::Vector2d s = warp.SourcePixel({grid.NodeX(i), py}, warp.NodeInverseDepth(i, j));
      (*gx)[j * grid.nodes_x + i] = static_cast<float>(s.x());
      (*gy)[j * grid.nodes_x + i] = static_cast<float>(s.y());
    }
  }
}

// The source coordinate of every pixel of output row y: the grid interpolated to the row once
// (into `row_s`, one value per node), then linear along x between nodes.
void RowSource(const RectifyGrid& grid, const std::vector<float>& g, int y,
               std::vector<float>* row_s, float* s) {
  const int step = grid.step_px, gw = grid.nodes_x;
  const int j0 = std::min(y / step, grid.nodes_y - 2);
  const float y0 = static_cast<float>(j0 * step);
  const float y1 = static_cast<float>(std::min((j0 + 1) * step, grid.height - 1));
  const float fy = (y - y0) / (y1 - y0);
  float* r = row_s->data();
  for (int i = 0; i < gw; ++i) {
    const size_t a = static_cast<size_t>(j0) * gw + i;
    r[i] = g[a] + fy * (g[a + gw] - g[a]);
  }
  for (int i0 = 0; i0 + 1 < gw; ++i0) {
    const int xa = i0 * step, xb = std::min((i0 + 1) * step, grid.width - 1);
    const float ds = (r[i0 + 1] - r[i0]) * (1.0f / static_cast<float>(xb - xa));
    const int x_end = (i0 + 2 == gw) ? xb + 1 : xb;
    FillLinear(r[i0], ds, x_end - xa, s + xa);
  }
}

}  // namespace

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
  const RectifyGrid grid = RectifyGrid::For(w, h, warp.options().grid_step_px);
  std::vector<float> gx, gy;
  SourceGrid(warp, grid, &gx, &gy);
  std::vector<float> row_s(grid.nodes_x), sx(w), sy(w);
  for (int y = 0; y < h; ++y) {
    RowSource(grid, gx, y, &row_s, sx.data());
    RowSource(grid, gy, y, &row_s, sy.data());
    uint8_t* valid_row = valid ? valid->data() + static_cast<size_t>(y) * w : nullptr;
    if (warp.options().interpolation == RectifyInterpolation::kBicubic) {
      SampleBicubicRow(rs_image, sx.data(), sy.data(), rectified->row(y), valid_row);
    } else {
      SampleBilinearClamped(rs_image, sx.data(), sy.data(), w, rectified->row(y), valid_row);
    }
  }
}

}  // namespace rsslam::rs
