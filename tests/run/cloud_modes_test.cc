// pointcloud.ply in its three forms (--cloud): the run is the same, the clouds shrink from full
// to keyframes to sparse, and the sparse cloud's points stand where the full cloud's are.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "rsslam/io/ply.h"
#include "rsslam/io/trajectory_io.h"
#include "support/cli.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::RunCli;

constexpr double kFocalPx = 250.0;

std::vector<PlyPoint> RunWithCloud(const fs::path& seq, const fs::path& out,
                                   const std::string& mode, std::string* trajectory) {
  const CliResult r = RunCli("run --dataset " + seq.string() + " --out " + out.string() +
                             " --seed 1 --quiet --cloud " + mode);
  EXPECT_EQ(r.exit_code, 0) << r.all();
  *trajectory = testing::ReadText(out / "trajectory.txt");
  return ReadPly((out / "pointcloud.ply").string()).points;
}

// Median distance of the points from their keyframes' camera centres (keyframes.txt, whose
// line k is the keyframe the points call k).
double MedianDistance(const std::vector<PlyPoint>& points, const fs::path& keyframes) {
  const auto kfs = ReadTumTrajectory(keyframes.string()).poses;
  std::vector<double> d;
  for (const PlyPoint& p : points) {
    if (p.keyframe < 0 || p.keyframe >= static_cast<int>(kfs.size())) continue;
    const Vec3 c = kfs[p.keyframe].T_w_c.translation();
    d.push_back((Vec3(p.x, p.y, p.z) - c).norm());
  }
  EXPECT_EQ(d.size(), points.size());
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

// Largest distance from a point of `query` to its nearest point of `cloud` (grid of cell `cell`;
// points farther than a cell count as a cell and a half away).
double WorstNearest(const std::vector<PlyPoint>& query, const std::vector<PlyPoint>& cloud,
                    double cell) {
  using Key = std::tuple<int64_t, int64_t, int64_t>;
  const auto key = [&](double x, double y, double z) {
    return Key{static_cast<int64_t>(std::floor(x / cell)),
               static_cast<int64_t>(std::floor(y / cell)),
               static_cast<int64_t>(std::floor(z / cell))};
  };
  std::map<Key, std::vector<Vec3>> grid;
  for (const PlyPoint& p : cloud) grid[key(p.x, p.y, p.z)].push_back(Vec3(p.x, p.y, p.z));
  double worst = 0;
  for (const PlyPoint& q : query) {
    const Vec3 v(q.x, q.y, q.z);
    const auto [i, j, k] = key(q.x, q.y, q.z);
    double best = 1.5 * cell;
    for (int64_t a = i - 1; a <= i + 1; ++a)
      for (int64_t b = j - 1; b <= j + 1; ++b)
        for (int64_t c = k - 1; c <= k + 1; ++c) {
          const auto it = grid.find(Key{a, b, c});
          if (it == grid.end()) continue;
          for (const Vec3& p : it->second) best = std::min(best, (p - v).norm());
        }
    worst = std::max(worst, best);
  }
  return worst;
}

TEST(CloudModes, SparseAndKeyframeCloudsShrinkTheFullCloudWithoutMovingIt) {
  const fs::path dir = testing::ScratchDir("cloud_modes");
  const CliResult sim = RunCli(
      "simulate --texture procedural --preset slow --frames 60 --seed 3 --width 320 --height 240 "
      "--fx 250 --quiet --out " +
      (dir / "seq").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.all();
  const fs::path seq = dir / "seq" / "gs";
  std::string t_full, t_keyframes, t_sparse;
  const std::vector<PlyPoint> full = RunWithCloud(seq, dir / "full", "full", &t_full);
  const std::vector<PlyPoint> kfs = RunWithCloud(seq, dir / "keyframes", "keyframes", &t_keyframes);
  const std::vector<PlyPoint> sparse = RunWithCloud(seq, dir / "sparse", "sparse", &t_sparse);
  // The cloud is written after the run: it cannot change it.
  ASSERT_GT(t_full.size(), 1000u);
  EXPECT_EQ(t_keyframes, t_full);
  EXPECT_EQ(t_sparse, t_full);
  ASSERT_GT(full.size(), 10000u);
  // Every second row and column keeps about a quarter of the estimates.
  EXPECT_NEAR(static_cast<double>(kfs.size()) / full.size(), 0.25, 0.05);
  EXPECT_GT(sparse.size(), 100u);
  EXPECT_LT(sparse.size(), kfs.size());
  // A sparse point is the mean of the points in its voxel (two pixels at the median distance):
  // within the voxel's diagonal of one of them.
  const double voxel = 2.0 * MedianDistance(full, dir / "full" / "keyframes.txt") / kFocalPx;
  EXPECT_LT(WorstNearest(sparse, full, 2.0 * voxel), std::sqrt(3.0) * voxel);
  for (const PlyPoint& p : sparse) {
    ASSERT_GE(p.intensity, 0.0f);
    ASSERT_LE(p.intensity, 255.0f);
  }
}

}  // namespace
}  // namespace rsslam
