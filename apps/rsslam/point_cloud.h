// The points of a run's pointcloud.ply (OutputOptions::cloud):
//   sparse     the keyframes' points on every second row and column merged in a voxel grid: one
//              point per occupied voxel (the mean position and grey value; the keyframe of its
//              first point), voxels of two pixels' footprint at the map's median point distance,
//              so a surface seen by many keyframes appears once, sparser than one view;
//   keyframes  each keyframe's points on every second pixel row and column;
//   full       every keyframe's every estimate.
// All three leave out the estimates System::MapPoints leaves out (variance, validity).
#pragma once

#include <vector>

#include "rsslam/io/ply.h"
#include "rsslam/system/system.h"
#include "run_config.h"

namespace rsslam::app {

std::vector<PlyPoint> MakeCloud(const system::System& system, CloudMode mode);

// The voxel edge of the sparse cloud: two pixels at the median of `distances` (world units from
// the points' keyframe cameras) for a camera of focal length `focal_px`.
double SparseVoxelSize(std::vector<float> distances, double focal_px);

}  // namespace rsslam::app
