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

// The samples' log corrections e = ln(ρ_sample / ρ_map) at their nearest pixels with an
// estimate, those within max_log_change of the median; the count and spread into `report`.
std::vector<std::pair<int, double>> UsedCorrections(const std::vector<DepthSample>& samples,
                                                    const DepthMap& depth, double max_log_change,
                                                    DepthCorrectionReport* report) {
  std::vector<std::pair<int, double>> on_map;  // pixel index, log correction
  for (const DepthSample& s : samples) {
    const int x = static_cast<int>(std::lround(s.pixel.x()));
    const int y = static_cast<int>(std::lround(s.pixel.y()));
    if (x < 0 || y < 0 || x >= depth.width || y >= depth.height || !(s.idepth > 0)) continue;
    const int i = depth.index(x, y);
    if (depth.valid[i] && depth.idepth[i] > 0)
      on_map.emplace_back(i, std::log(s.idepth / depth.idepth[i]));
  }
  std::vector<std::pair<int, double>> used;
  if (on_map.empty()) return used;
  std::vector<double> e;
  for (const auto& u : on_map) e.push_back(u.second);
  const double median_on_map = Median(e);
  e.clear();
  for (const auto& u : on_map) {
    if (std::abs(u.second - median_on_map) > max_log_change) continue;
    used.push_back(u);
    e.push_back(u.second);
  }
  report->used = static_cast<int>(used.size());
  if (used.empty()) return used;
  report->median = Median(e);
  for (double& x : e) x = std::abs(x - report->median);
  report->spread = Median(e);
  return used;
}

// A grid of `cell`-pixel cells: the median correction of each cell's samples less `median`,
// empty cells filled from their neighbours.
struct CellField {
  int cell = 1, nx = 0, ny = 0;
  std::vector<double> e;
  double At(int cx, int cy) const {
    return e[std::clamp(cy, 0, ny - 1) * nx + std::clamp(cx, 0, nx - 1)];
  }
};

CellField MakeField(const std::vector<std::pair<int, double>>& used, double median, int cell,
                    const DepthMap& depth) {
  CellField f;
  f.cell = cell;
  f.nx = (depth.width + cell - 1) / cell;
  f.ny = (depth.height + cell - 1) / cell;
  std::vector<std::vector<double>> in_cell(static_cast<size_t>(f.nx) * f.ny);
  for (const auto& [i, e] : used)
    in_cell[(i / depth.width) / cell * f.nx + (i % depth.width) / cell].push_back(e);
  f.e.assign(in_cell.size(), 0.0);
  std::vector<uint8_t> known(in_cell.size(), 0);
  for (size_t c = 0; c < in_cell.size(); ++c) {
    if (in_cell[c].empty()) continue;
    f.e[c] = Median(in_cell[c]) - median;
    known[c] = 1;
  }
  FillEmptyCells(f.nx, f.ny, &f.e, &known);
  return f;
}

// Every estimate × exp of the field interpolated bilinearly between the cells' centres.
void ApplyField(const CellField& f, DepthMap* depth) {
  for (int y = 0; y < depth->height; ++y) {
    const double fy = (y + 0.5) / f.cell - 0.5;
    const int cy = static_cast<int>(std::floor(fy));
    const double wy = fy - cy;
    for (int x = 0; x < depth->width; ++x) {
      const int i = depth->index(x, y);
      if (!depth->valid[i]) continue;
      const double fx = (x + 0.5) / f.cell - 0.5;
      const int cx = static_cast<int>(std::floor(fx));
      const double wx = fx - cx;
      const double e = (1 - wy) * ((1 - wx) * f.At(cx, cy) + wx * f.At(cx + 1, cy)) +
                       wy * ((1 - wx) * f.At(cx, cy + 1) + wx * f.At(cx + 1, cy + 1));
      const float scale = static_cast<float>(std::exp(e));
      depth->idepth[i] *= scale;
      depth->idepth_smoothed[i] *= scale;
      depth->idepth_var[i] *= scale * scale;
    }
  }
}

}  // namespace

DepthCorrectionReport CorrectDepth(const std::vector<DepthSample>& samples, DepthMap* depth,
                                   int samples_per_cell, double max_log_change,
                                   double min_samples_per_px) {
  DepthCorrectionReport report;
  report.samples = static_cast<int>(samples.size());
  const std::vector<std::pair<int, double>> used =
      UsedCorrections(samples, *depth, max_log_change, &report);
  const double min_samples = min_samples_per_px * depth->width * depth->height;
  if (report.used < std::max(1.0, min_samples)) return report;
  report.applied = true;
  // Cells holding about samples_per_cell used samples each.
  const double pixels = static_cast<double>(depth->width) * depth->height;
  const int cell =
      std::max(1, static_cast<int>(std::sqrt(pixels * samples_per_cell / report.used)));
  ApplyField(MakeField(used, report.median, cell, *depth), depth);
  return report;
}

}  // namespace rsslam::window
