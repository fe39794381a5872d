// Spatial regularisation of a semi-dense inverse-depth map (LSD-SLAM's regularizeDepthMap and
// regularizeDepthMapFillHoles). Both read a snapshot and write a new one, so rows are independent.
// The window loops run over lane blocks of consecutive pixels without branches (regularize.cc),
// with the plain per-pixel loop's results bit for bit.
#pragma once

#include "rsslam/depth/options.h"
#include "rsslam/map/depth_map.h"
#include "rsslam/map/frame.h"

namespace rsslam::depth {

// Writes idepth_smoothed = variance-weighted mean over compatible neighbours (diff² below
// compatible_sigmas2 × (var + var_n)); drops estimates whose window validity sum is below
// keep_min_validity_sum and, with remove_occlusions, those surrounded mostly by closer,
// incompatible neighbours (the occluded side of a propagated depth edge). Returns how many
// estimates were dropped.
int Regularize(const RegularizeOptions& options, bool remove_occlusions, int num_threads,
               DepthMap* depth);

// Fills invalid candidate pixels (|∇I| ≥ min_gradient, blacklist ≥ blacklist_min) whose window
// validity sum reaches fill_min_validity_sum with the inverse-variance weighted mean of their
// neighbours, variance fill_var and validity 0. Returns how many were filled.
int FillHoles(const Frame& kf_frame, const RegularizeOptions& options, float min_gradient,
              int blacklist_min, int num_threads, DepthMap* depth);

// Whether this CPU runs the 8-lane (AVX2) window loops (RegularizeOptions::allow_avx2).
bool RegularizeAvx2Available();

}  // namespace rsslam::depth
