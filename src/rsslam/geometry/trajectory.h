// A trajectory: camera-to-world poses with timestamps in seconds (the first-row exposure time,
// DESIGN.md §4), in time order. What TUM files hold and what eval/ compares.
#pragma once

#include <vector>

#include "rsslam/geometry/se3.h"

namespace rsslam {

struct StampedPose {
  double t = 0.0;  // seconds
  SE3 T_w_c;       // camera-to-world
};

using Trajectory = std::vector<StampedPose>;

}  // namespace rsslam
