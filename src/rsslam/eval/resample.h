// Resampling an estimated trajectory at the reference's keys (times or frame indices), thesis
// §3.2 "Interpolation": the two runs create keyframes at different frames, so the estimate is
// interpolated where the reference has poses. Positions: PCHIP per coordinate (pchip.h);
// rotations: SLERP between the two bracketing estimated poses. No extrapolation: reference keys
// outside the estimate's span are dropped and counted.
#pragma once

#include <cstddef>
#include <vector>

#include "rsslam/geometry/trajectory.h"

namespace rsslam::eval {

struct ResampledTrajectory {
  std::vector<size_t> query;  // which query keys were sampled (indices into `query_keys`)
  std::vector<SE3> T_w_c;     // the estimate at those keys
  size_t dropped = 0;         // query keys outside the estimate's span
};

// `est_keys` strictly increasing, one per pose of `est`, at least two.
ResampledTrajectory ResampleAt(const std::vector<double>& est_keys, const Trajectory& est,
                               const std::vector<double>& query_keys);

}  // namespace rsslam::eval
