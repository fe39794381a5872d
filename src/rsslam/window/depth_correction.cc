#include "rsslam/window/depth_correction.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace rsslam::window {
namespace {

double Median(std::vector<double> v) {
  auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Cells without a value take the mean of their known 4-neighbours, ring by ring outwards.
void FillEmptyCells(int nx, int ny, std::vector<double>* e, std::vector<uint8_t>* known) {
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<uint8_t> next = *known;
    for (int cy = 0; cy < ny; ++cy) {
      for (int cx = 0; cx < nx; ++cx) {
        const int c = cy * nx + cx;
        if ((*known)[c]) continue;
        double sum = 0;
        int n = 0;
        for (const auto& [dx, dy] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}}) {
          const int x = cx + dx, y = cy + dy;
          if (x < 0 || y < 0 || x >= nx || y >= ny || !(*known)[y * nx + x]) continue;
          sum += (*e)[y * nx + x];
          ++n;
        }
        if (n == 0) continue;
        (*e)[c] = sum / n;
        next[c] = 1;
        changed = true;
      }
    }
    *known = std::move(next);
  }
}

}  // namespace

DepthCorrectionReport CorrectDepth(const std::vector<DepthSample>& samples, DepthMap* depth,
                                   int samples_per_cell, double max_log_change,
                                   double min_samples_per_px) {
  DepthCorrectionReport report;
  report.samples = static_cast<int>(samples.size());
  std::vector<std::pair<int, double>> on_map;  // pixel index, log correction
  for (const DepthSample& s : samples) {
    const int x = static_cast<int>(std::lround(s.pixel.x()));
    const int y = static_cast<int>(std::lround(s.pixel.y()));
    if (x < 0 || y < 0 || x >= depth->width || y >= depth->height || !(s.idepth > 0)) continue;
    const int i = depth->index(x, y);
    if (depth->valid[i] && depth->idepth[i] > 0)
      on_map.emplace_back(i, std::log(s.idepth / depth->idepth[i]));
  }
  if (on_map.empty()) return report;
  std::vector<double> all;
  for (const auto& u : on_map) all.push_back(u.second);
  const double median_on_map = Median(all);
  std::vector<std::pair<int, double>> used;
  all.clear();
  for (const auto& [i, e] : on_map) {
    if (std::abs(e - median_on_map) > max_log_change) continue;
    used.emplace_back(i, e);
    all.push_back(e);
  }
  report.used = static_cast<int>(used.size());
  const double min_samples = min_samples_per_px * depth->width * depth->height;
  if (report.used < std::max(1.0, min_samples)) return report;
  report.applied = true;
  report.median = Median(all);
  for (double& e : all) e = std::abs(e - report.median);
  report.spread = Median(all);

  const int cell =
      std::max(1, static_cast<int>(std::sqrt(static_cast<double>(depth->width) * depth->height *
                                             samples_per_cell / static_cast<double>(used.size()))));
  const int nx = (depth->width + cell - 1) / cell, ny = (depth->height + cell - 1) / cell;
  std::vector<std::vector<double>> in_cell(static_cast<size_t>(nx) * ny);
  for (const auto& [i, e] : used) {
    in_cell[(i / depth->width) / cell * nx + (i % depth->width) / cell].push_back(e);
  }
  std::vector<double> field(in_cell.size(), 0.0);
  std::vector<uint8_t> known(in_cell.size(), 0);
  for (size_t c = 0; c < in_cell.size(); ++c) {
    if (in_cell[c].empty()) continue;
    field[c] = Median(in_cell[c]) - report.median;
    known[c] = 1;
  }
  FillEmptyCells(nx, ny, &field, &known);

  const auto at = [&](int cx, int cy) {
    return field[std::clamp(cy, 0, ny - 1) * nx + std::clamp(cx, 0, nx - 1)];
  };
  for (int y = 0; y < depth->height; ++y) {
    const double fy = (y + 0.5) / cell - 0.5;
    const int cy = static_cast<int>(std::floor(fy));
    const double wy = fy - cy;
    for (int x = 0; x < depth->width; ++x) {
      const int i = depth->index(x, y);
      if (!depth->valid[i]) continue;
      const double fx = (x + 0.5) / cell - 0.5;
      const int cx = static_cast<int>(std::floor(fx));
      const double wx = fx - cx;
      const double e = (1 - wy) * ((1 - wx) * at(cx, cy) + wx * at(cx + 1, cy)) +
                       wy * ((1 - wx) * at(cx, cy + 1) + wx * at(cx + 1, cy + 1));
      const float f = static_cast<float>(std::exp(e));
      depth->idepth[i] *= f;
      depth->idepth_smoothed[i] *= f;
      depth->idepth_var[i] *= f * f;
    }
  }
  return report;
}

}  // namespace rsslam::window
