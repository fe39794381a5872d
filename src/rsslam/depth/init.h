// Initial depth of the first keyframe: random (LSD-SLAM's, reproducible from a seed; the source of
// the run-to-run variation the stability metric measures) or from ground truth (tests).
#pragma once

#include <cstdint>

#include "rsslam/depth/options.h"
#include "rsslam/image/image.h"
#include "rsslam/map/keyframe.h"

namespace rsslam::depth {

// Candidate pixels (|∇I| ≥ min_gradient) get inverse depth uniform in [random_min, random_max]
// with variance random_var; the sequence depends only on `seed` (its own generator, no global).
void InitRandomDepth(uint64_t seed, const InitOptions& options, float min_gradient, Keyframe* kf);

// Candidate pixels get 1 / (z_depth / depth_unit) (z-depth image in metres, 0 = unknown) with
// variance ground_truth_var; depth_unit lets tests express the map in a normalised scale.
void InitDepthFromGroundTruth(const ImageF& z_depth, double depth_unit, const InitOptions& options,
                              float min_gradient, Keyframe* kf);

}  // namespace rsslam::depth
