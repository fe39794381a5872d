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

// Points of `host` (window index `host_index`) from its filter's estimates `depth` (keyframe
// units; host.scale converts them), at most `budget`, with their host pattern and weights and the
// filter's estimate as their depth prior.
std::vector<WindowPoint> SelectPoints(const WindowFrame& host, int host_index,
                                      const DepthMap& depth, int budget,
                                      const WindowOptions& options);

// A point at host pixel (u, v) (integers) with inverse depth `idepth` (window units): its pattern
// samples and gradient weights from the host image.
WindowPoint MakePoint(const WindowFrame& host, int host_index, int u, int v, double idepth,
                      const WindowOptions& options);

}  // namespace rsslam::window
