#include "point_cloud.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "rsslam/util/key_index.h"

namespace rsslam::app {
namespace {

// Points are visited on every fourth row and column to find the median distance, and on every
// second one to fill the voxels (a quarter of the hashing of a full pass, for fewer voxels).
constexpr int kDistanceSampleStep = 4;
constexpr int kVoxelSampleStep = 2;

struct VoxelSum {
  double x = 0, y = 0, z = 0, intensity = 0;
  int32_t count = 0;
  int32_t keyframe = -1;
};

uint64_t VoxelKey(const system::MapPoint& m, double inv_size) {
  // 21 bits per axis around the origin: ±2^20 voxels.
  const auto cell = [&](float v) {
    const int64_t c = static_cast<int64_t>(std::floor(v * inv_size)) + (int64_t{1} << 20);
    return static_cast<uint64_t>(std::clamp<int64_t>(c, 0, (int64_t{1} << 21) - 1));
  };
  return cell(m.x) | cell(m.y) << 21 | cell(m.z) << 42;
}

std::vector<PlyPoint> SparseCloud(const system::System& system) {
  std::vector<float> distances;
  system::MapPointFilter sample;
  sample.pixel_step = kDistanceSampleStep;
  system.VisitMapPoints([&](const system::MapPoint& m) { distances.push_back(m.distance); },
                        sample);
  if (distances.empty()) return {};
  const size_t sampled = distances.size();  // a sixteenth of the points, a quarter of those filled
  const double inv_size = 1.0 / SparseVoxelSize(std::move(distances), system.options().camera.fx);
  // In the order first seen. The fill visits about four times the sampled points and opens at
  // most a voxel for each: capacity beyond the voxels found is never touched (not resident), and
  // the sums are seldom copied to grow.
  std::vector<VoxelSum> sums;
  sums.reserve(4 * sampled + 1024);
  {
    KeyIndex index(sampled);  // grows as needed; its slots are written, hence resident
    system::MapPointFilter fill;
    fill.pixel_step = kVoxelSampleStep;
    system.VisitMapPoints(
        [&](const system::MapPoint& m) {
          if (!std::isfinite(m.x) || !std::isfinite(m.y) || !std::isfinite(m.z)) return;
          bool added = false;
          const uint32_t voxel = index.Find(VoxelKey(m, inv_size), &added);
          if (added) sums.push_back({0, 0, 0, 0, 0, m.keyframe_id});
          VoxelSum& s = sums[voxel];
          s.x += m.x;
          s.y += m.y;
          s.z += m.z;
          s.intensity += m.intensity;
          ++s.count;
        },
        fill);
  }  // the index is freed before the cloud is made
  std::vector<PlyPoint> cloud;
  cloud.reserve(sums.size());
  for (const VoxelSum& s : sums) {
    const double n = static_cast<double>(s.count);
    cloud.push_back({static_cast<float>(s.x / n), static_cast<float>(s.y / n),
                     static_cast<float>(s.z / n), static_cast<float>(s.intensity / n), s.keyframe});
  }
  return cloud;
}

}  // namespace

double SparseVoxelSize(std::vector<float> distances, double focal_px) {
  if (distances.empty() || !(focal_px > 0)) return 1.0;
  const auto mid = distances.begin() + distances.size() / 2;
  std::nth_element(distances.begin(), mid, distances.end());
  const double size = 2.0 * *mid / focal_px;
  return size > 0 && std::isfinite(size) ? size : 1.0;
}

std::vector<PlyPoint> MakeCloud(const system::System& system, CloudMode mode) {
  if (mode == CloudMode::kSparse) return SparseCloud(system);
  std::vector<PlyPoint> cloud;
  system::MapPointFilter filter;
  filter.pixel_step = mode == CloudMode::kKeyframes ? 2 : 1;
  // keyframe_id is the keyframe's position in KeyframeTrajectory, hence in keyframes.txt.
  system.VisitMapPoints(
      [&](const system::MapPoint& m) {
        cloud.push_back({m.x, m.y, m.z, m.intensity, m.keyframe_id});
      },
      filter);
  return cloud;
}

}  // namespace rsslam::app
