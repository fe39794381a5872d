// Which of a keyframe's depth-filter estimates become window points: well spread over the image
// (one per cell of a grid sized to the budget), each the strongest gradient of its cell among the
// estimates the filter is confident of (DSO selects by gradient per block too), away from the
// filter's depth discontinuities.
#pragma once

#include <vector>

#include "rsslam/map/depth_map.h"
#include "rsslam/window/frame.h"
#include "rsslam/window/options.h"

namespace rsslam::window {

// A pixel chosen from a keyframe's depth-filter estimates, with its estimate (keyframe units).
struct Candidate {
  int x = 0, y = 0;
  float idepth = 0, idepth_var = 0;
  int cell = 0;  // the grid cell it was chosen in
};

// Pixels this far from the border leave room for a pattern's bilinear lookups.
inline constexpr int kCandidateMargin = kPatternRadius + 2;

// The candidates of `depth` in at most `budget` cells of a grid sized to the budget: in each, the
// `per_cell` strongest gradients of `image` among the confident estimates away from the
// filter's depth discontinuities, strongest first.
std::vector<Candidate> SelectCandidates(const ImageF& image, const DepthMap& depth,
                                        int budget, const WindowOptions& options,
                                        int per_cell = 1);

// The point of candidate `c` at its pixel of `host` (window index `host_index`), the candidate's
// estimate its depth prior (host.scale converts the units).
WindowPoint PointOf(const WindowFrame& host, int host_index, const Candidate& c,
                    const WindowOptions& options);

// A point at host pixel (u, v) (integers) with inverse depth `idepth` (window units): its pattern
// samples and gradient weights from the host image.
WindowPoint MakePoint(const WindowFrame& host, int host_index, int u, int v, double idepth,
                      const WindowOptions& options);

}  // namespace rsslam::window
