#include "rsslam/experiments/truth.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "rsslam/util/error.h"
#include "rsslam/window/depth_correction.h"

namespace rsslam::experiments {

float TrueDepthScale(const DepthMap& depth, const ImageF& z_m) {
  RSSLAM_CHECK(z_m.width() == depth.width && z_m.height() == depth.height);
  std::vector<float> ratios;
  ratios.reserve(depth.size() / 4);
  for (int y = 0; y < depth.height; ++y) {
    const float* z = z_m.row(y);
    for (int x = 0; x < depth.width; ++x) {
      const int i = depth.index(x, y);
      if (depth.valid[i] && z[x] > 0 && depth.idepth[i] > 0)
        ratios.push_back(depth.idepth[i] * z[x]);
    }
  }
  if (ratios.empty()) return 0.0f;
  auto mid = ratios.begin() + ratios.size() / 2;
  std::nth_element(ratios.begin(), mid, ratios.end());
  return *mid;
}

void ReplaceWithTrueDepth(const ImageF& z_m, float s, DepthMap* depth,
                          const std::vector<uint8_t>* only) {
  RSSLAM_CHECK(z_m.width() == depth->width && z_m.height() == depth->height);
  RSSLAM_CHECK(s > 0);
  RSSLAM_CHECK(only == nullptr || only->size() == depth->size());
  for (int y = 0; y < depth->height; ++y) {
    const float* z = z_m.row(y);
    for (int x = 0; x < depth->width; ++x) {
      const int i = depth->index(x, y);
      if (!depth->valid[i] || (only && !(*only)[i])) continue;
      if (z[x] > 0) {
        depth->idepth[i] = depth->idepth_smoothed[i] = s / z[x];
      } else {
        depth->valid[i] = 0;
      }
    }
  }
}

SpreadPoints SelectSpreadPoints(const DepthMap& depth, int points) {
  SpreadPoints out;
  if (points <= 0 || depth.size() == 0) return out;
  out.cell = std::max(
      1, static_cast<int>(std::sqrt(static_cast<double>(depth.width) * depth.height / points)));
  out.cells_x = (depth.width + out.cell - 1) / out.cell;
  out.cells_y = (depth.height + out.cell - 1) / out.cell;
  for (int y0 = 0; y0 < depth.height; y0 += out.cell) {
    for (int x0 = 0; x0 < depth.width; x0 += out.cell) {
      int best = -1;
      for (int y = y0; y < std::min(y0 + out.cell, depth.height); ++y) {
        for (int x = x0; x < std::min(x0 + out.cell, depth.width); ++x) {
          const int i = depth.index(x, y);
          if (depth.valid[i] && (best < 0 || depth.idepth_var[i] < depth.idepth_var[best])) best = i;
        }
      }
      out.pixel.push_back(best);
    }
  }
  return out;
}

std::vector<uint8_t> SpreadPointsMask(const DepthMap& depth, const SpreadPoints& points) {
  std::vector<uint8_t> mask(depth.size(), 0);
  for (const int best : points.pixel) {
    if (best < 0) continue;
    const int bx = best % depth.width, by = best / depth.width;
    for (int dy = -2; dy <= 2; ++dy) {
      for (int dx = std::abs(dy) - 2; dx <= 2 - std::abs(dy); ++dx) {
        const int x = bx + dx, y = by + dy;
        if (x >= 0 && y >= 0 && x < depth.width && y < depth.height) mask[depth.index(x, y)] = 1;
      }
    }
  }
  return mask;
}

void CorrectTowardsTrueDepth(const ImageF& z_m, float s, const SpreadPoints& points,
                             DepthMap* depth) {
  RSSLAM_CHECK(z_m.width() == depth->width && z_m.height() == depth->height);
  std::vector<window::DepthSample> samples;
  for (const int i : points.pixel) {
    if (i < 0) continue;
    const int x = i % depth->width, y = i / depth->width;
    const float z = z_m.row(y)[x];
    if (z > 0) samples.push_back({Eigen::Vector2d(x, y), s / z});
  }
  window::CorrectDepth(samples, depth, /*samples_per_cell=*/1, /*max_log_change=*/1e30,
                       /*min_samples_per_px=*/0);
}

TrueDepthError MeasureTrueDepthError(const DepthMap& depth, const ImageF& z_m) {
  TrueDepthError out;
  out.scale = TrueDepthScale(depth, z_m);
  if (!(out.scale > 0)) return out;
  std::vector<double> abs_e;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double sum = 0;
  for (int y = 0; y < depth.height; ++y) {
    const float* z = z_m.row(y);
    const double yn = 2.0 * y / std::max(1, depth.height - 1) - 1.0;
    for (int x = 0; x < depth.width; ++x) {
      const int i = depth.index(x, y);
      if (!depth.valid[i] || !(z[x] > 0) || !(depth.idepth[i] > 0)) continue;
      const double e = std::log(depth.idepth[i] * z[x] / out.scale);
      const Eigen::Vector3d j(1.0, 2.0 * x / std::max(1, depth.width - 1) - 1.0, yn);
      A += j * j.transpose();
      b += j * e;
      sum += e;
      abs_e.push_back(std::abs(e));
    }
  }
  out.points = static_cast<int>(abs_e.size());
  if (abs_e.empty()) return out;
  out.mean = sum / abs_e.size();
  std::sort(abs_e.begin(), abs_e.end());
  out.median_abs = abs_e[abs_e.size() / 2];
  out.p90_abs = abs_e[abs_e.size() * 9 / 10];
  if (A.determinant() > 1e-9) {
    const Eigen::Vector3d plane = A.ldlt().solve(b);
    out.slope_x = plane(1);
    out.slope_y = plane(2);
  }
  return out;
}

Vec6 TrueReadoutVelocity(const std::function<SE3(double)>& T_w_c_at, double t_s, double readout_s,
                         double metres_per_unit) {
  RSSLAM_CHECK(readout_s > 0 && metres_per_unit > 0);
  const SE3 T_c0_c = T_w_c_at(t_s).Inverse() * T_w_c_at(t_s + readout_s);
  Vec6 nu;
  nu.head<3>() = T_c0_c.translation() / (readout_s * metres_per_unit);
  nu.tail<3>() = T_c0_c.so3().Log() / readout_s;
  return nu;
}

rs::InverseDepthGrid TrueDepthGrid(const ImageF& z_m, int grid_step_px, double plane_depth_m) {
  rs::InverseDepthGrid grid;
  grid.grid = rs::RectifyGrid::For(z_m.width(), z_m.height(), grid_step_px);
  grid.idepth.resize(grid.grid.size());
  for (int j = 0; j < grid.grid.nodes_y; ++j) {
    for (int i = 0; i < grid.grid.nodes_x; ++i) {
      const float zn = z_m(grid.grid.NodeX(i), grid.grid.NodeY(j));
      grid.idepth[static_cast<size_t>(j) * grid.grid.nodes_x + i] =
          zn > 0 ? 1.0f / zn : static_cast<float>(1.0 / plane_depth_m);
    }
  }
  return grid;
}

}  // namespace rsslam::experiments
