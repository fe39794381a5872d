// Aligned float arrays for the structure-of-arrays buffers of the trackers' hot loops.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace rsslam {

using AlignedFloats = std::vector<float, Eigen::aligned_allocator<float>>;

// Lane count the hot loops are blocked by; SoA buffers are padded to a multiple of it.
inline constexpr int kTrackingLanes = 8;

inline int PadToLanes(int n) { return (n + kTrackingLanes - 1) / kTrackingLanes * kTrackingLanes; }

}  // namespace rsslam
