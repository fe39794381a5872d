// The ground truth of a simulator dataset (`rsslam simulate --write-depth`: SEQ/gs and SEQ/rs,
// each with images/, depth/, times.txt and groundtruth_dense.txt), as functions of a frame's
// first-row time.
#pragma once

#include <functional>
#include <string>

#include "rsslam/geometry/se3.h"
#include "rsslam/image/image.h"

namespace rsslam::experiments {

// z-depth in metres of every pixel of the frame at t_s of a simulator folder (depth/NNNNNN.png,
// 16-bit, 5000 = 1 m); InputError naming the file when it is missing.
std::function<ImageF(double)> DepthSource(const std::string& folder);
// The grey image of the frame at t_s (images/NNNNNN.png).
std::function<ImageF(double)> ImageSource(const std::string& folder);
// The camera-to-world pose at any time from a TUM trajectory (e.g. groundtruth_dense.txt).
std::function<SE3(double)> MotionSource(const std::string& trajectory_path);

}  // namespace rsslam::experiments
