// Ground truth in the estimates' terms (for the oracle experiments, oracle_hooks.h): a keyframe's
// scale against the true depth, the true depth in that scale and its error, the true readout
// velocity in the aware tracker's model, the true depth at the rectifier's grid nodes.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "rsslam/geometry/se3.h"
#include "rsslam/image/image.h"
#include "rsslam/map/depth_map.h"
#include "rsslam/rs/rectifier.h"

namespace rsslam::experiments {

// The keyframe's scale against the truth: the median over the pixels with an estimate and a
// true depth of idepth · z (inverse depth in keyframe units = s / z in metres, so keyframe
// lengths = metres / s). 0 when no pixel has both.
float TrueDepthScale(const DepthMap& depth, const ImageF& z_m);

// idepth and idepth_smoothed := s / z where the map has an estimate and z > 0 (the variances,
// validity and the set of estimated pixels stay); estimates without a true depth are dropped.
// With `only`, just at the pixels where it is non-zero.
void ReplaceWithTrueDepth(const ImageF& z_m, float s, DepthMap* depth,
                          const std::vector<uint8_t>* only = nullptr);

// About `points` well-spread estimates of `depth`: per cell of a grid sized to the count, the one
// of lowest variance (pixel index, −1 where a cell has none), cells row by row.
struct SpreadPoints {
  int cell = 1, cells_x = 0, cells_y = 0;
  std::vector<int> pixel;
};
SpreadPoints SelectSpreadPoints(const DepthMap& depth, int points);

// The pixels of the diamond |dx| + |dy| <= 2 around each spread point: the pixels a window
// point's residual pattern covers (window/frame.h), as a per-pixel mask.
std::vector<uint8_t> SpreadPointsMask(const DepthMap& depth, const SpreadPoints& points);

// Every estimate corrected by the true depth at the spread points, the window's way
// (window/depth_correction.h, one point per cell): what the window's refined points could give
// the map at best.
void CorrectTowardsTrueDepth(const ImageF& z_m, float s, const SpreadPoints& points,
                             DepthMap* depth);

// How far a keyframe's depth is from the truth in its own scale s (TrueDepthScale): over the
// pixels with an estimate and a true depth, e = ln(idepth · z / s); its median and 90th
// percentile of |e|, its mean, and the slopes of a least-squares plane e ≈ a + b_x x_n + b_y y_n
// (x_n, y_n in [−1, 1] across the image): a slope means a tilt of the map, e.g. the rows'
// geometry of a rolling shutter handled wrongly.
struct TrueDepthError {
  int points = 0;
  float scale = 0;
  double median_abs = 0, p90_abs = 0, mean = 0;
  double slope_x = 0, slope_y = 0;
};
TrueDepthError MeasureTrueDepthError(const DepthMap& depth, const ImageF& z_m);

// The mean velocity over a readout, (v, ω) in the first-row camera per second as the aware
// tracker's model T_c0_c(τ) = [Exp(τ ω) | τ v] (tracking/rs_projection.h), from the truth at the
// first and last row: ω = Log(R_c0_c(t_r)) / t_r, v = t_c0_c(t_r) / t_r; v in metres / s.
Vec6 TrueReadoutVelocity(const std::function<SE3(double)>& T_w_c_at, double t_s, double readout_s,
                         double metres_per_unit = 1.0);

// The scene's inverse depth at the rectifier's grid nodes from a true z-depth image (the plane
// at `plane_depth_m` where it has none), for rs::RowWarp.
rs::InverseDepthGrid TrueDepthGrid(const ImageF& z_m, int grid_step_px, double plane_depth_m);

}  // namespace rsslam::experiments
