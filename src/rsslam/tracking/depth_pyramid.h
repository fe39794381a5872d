// Inverse-depth pyramid of a keyframe's semi-dense DepthMap, matching the image pyramid
// (Downsample2x2) and PinholeCamera::AtLevel: level-l pixel (x, y) covers level-(l−1) pixels
// 2x..2x+1, 2y..2y+1.
#pragma once

#include <cstddef>  // map/depth_map.h uses size_t without including it
#include <vector>

#include "rsslam/map/depth_map.h"

namespace rsslam {

// Half-size depth map, LSD-SLAM's rule: the valid pixels of each 2×2 block are averaged with
// inverse-variance weights, idepth = Σ(d/V) / Σ(1/V) and V = 1 / Σ(1/V); a block without a
// valid pixel is invalid. Pixels with a non-finite or non-positive idepth or variance are
// treated as invalid.
DepthMap DownsampleDepth(const DepthMap& in);

// True where `depth` holds an estimate the trackers can use (valid, finite, idepth > 0, V > 0).
inline bool UsableIdepth(const DepthMap& depth, int i) {
  const float d = depth.idepth[i], v = depth.idepth_var[i];
  return depth.valid[i] != 0 && d > 0.0f && v > 0.0f && d < 1e30f && v < 1e30f;
}

// levels[0] is the input; levels[l] = DownsampleDepth(levels[l − 1]).
struct DepthPyramid {
  std::vector<DepthMap> levels;
  static DepthPyramid Build(const DepthMap& level0, int num_levels);
};

}  // namespace rsslam
