#include "rsslam/rs/readout_search.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "rsslam/util/error.h"

namespace rsslam::rs {

std::vector<double> ReadoutGrid(double min_s, double max_s, int steps) {
  if (!(min_s >= 0.0) || !(max_s > min_s) || !std::isfinite(max_s))
    throw InputError("", 0, "readout range must satisfy 0 <= min < max (seconds)");
  if (steps < 2) throw InputError("", 0, "readout grid needs at least 2 steps");
  std::vector<double> grid(steps);
  for (int i = 0; i < steps; ++i) grid[i] = min_s + (max_s - min_s) * i / (steps - 1);
  return grid;
}

ReadoutEstimate ChooseReadout(const std::vector<ReadoutCandidate>& c) {
  for (size_t i = 1; i < c.size(); ++i) {
    if (!(c[i].readout_s > c[i - 1].readout_s))
      throw InputError("", 0, "readout candidates must be strictly increasing");
  }
  // Admissible: a finite score and no more lost frames than the fewest any finite run lost.
  long fewest_lost = std::numeric_limits<long>::max();
  for (const auto& k : c) {
    if (std::isfinite(k.score)) fewest_lost = std::min(fewest_lost, k.lost_frames);
  }
  if (fewest_lost == std::numeric_limits<long>::max())
    throw InputError("", 0, "no readout candidate gave a usable run");
  auto admissible = [&](size_t i) {
    return std::isfinite(c[i].score) && c[i].lost_frames == fewest_lost;
  };

  ReadoutEstimate e;
  double worst = -std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < c.size(); ++i) {
    if (!admissible(i)) continue;
    worst = std::max(worst, c[i].score);
    if (e.best_index < 0 || c[i].score < c[e.best_index].score) e.best_index = static_cast<int>(i);
  }
  const size_t b = static_cast<size_t>(e.best_index);
  e.readout_s = c[b].readout_s;
  e.contrast = worst > 0 ? c[b].score / worst : 1.0;
  e.at_grid_edge = (b == 0 || b + 1 == c.size());
  if (e.at_grid_edge || !admissible(b - 1) || !admissible(b + 1)) return e;

  // Vertex of the parabola through (x0, y0), (x1, y1), (x2, y2), x1 the best: with
  // d0 = x0 − x1, d2 = x2 − x1, e0 = y0 − y1, e2 = y2 − y1 ≥ 0 the vertex is at
  // x1 + (d0² e2 − d2² e0) / (2 (d0 e2 − d2 e0)). It lies in [x0, x2] because y1 is the lowest.
  const double d0 = c[b - 1].readout_s - c[b].readout_s, d2 = c[b + 1].readout_s - c[b].readout_s;
  const double e0 = c[b - 1].score - c[b].score, e2 = c[b + 1].score - c[b].score;
  const double denominator = 2.0 * (d0 * e2 - d2 * e0);
  if (!(std::abs(denominator) > 0.0)) return e;  // flat: keep the grid point
  const double vertex = c[b].readout_s + (d0 * d0 * e2 - d2 * d2 * e0) / denominator;
  e.readout_s = std::clamp(vertex, c[b - 1].readout_s, c[b + 1].readout_s);
  e.refined = true;
  return e;
}

}  // namespace rsslam::rs
