// rsslam's evaluation on real trajectories against the figures other tools stored or printed
// for them (constants and their origin: the shared data folder's README).
#include <gtest/gtest.h>

#include "rsslam/eval/evaluate.h"
#include "rsslam/io/trajectory_io.h"
#include "support/test_paths.h"

namespace rsslam::eval {
namespace {

std::string DataPath(const std::string& rel) {
  return (testing::SharedDataDir() / "trajectory-eval-data" / rel).string();
}

TrajectoryInput ToInput(const TrajectoryFile& f) {
  return TrajectoryInput{f.path, f.poses, f.frame_index, f.has_times};
}

// evo's res_files/orb_ape.zip: evo_ape kitti KITTI_00_gt.txt KITTI_00_ORB.txt -a (SE(3) Umeyama).
TEST(RealData, Kitti00OrbSe3ApeMatchesEvo) {
  RSSLAM_REQUIRE_DATA("trajectory-eval-data/evo-testdata");
  const auto gt = ToInput(ReadKittiPoses(DataPath("evo-testdata/KITTI_00_gt.txt")));
  const auto est = ToInput(ReadKittiPoses(DataPath("evo-testdata/KITTI_00_ORB.txt")));
  EvalOptions o;
  o.association = AssociationKind::kIndex;
  o.alignment = AlignmentKind::kSE3;
  o.rpe.unit = DeltaUnit::kFrames;
  const EvalResult r = Evaluate(gt, est, o);
  EXPECT_EQ(r.pairs, 4541u);
  EXPECT_NEAR(r.ate_m.rmse, 1.303450, 1e-5);
  EXPECT_NEAR(r.ate_m.mean, 1.156997, 1e-5);
  EXPECT_NEAR(r.ate_m.median, 1.065625, 1e-5);
  EXPECT_NEAR(r.ate_m.std, 0.600282, 1e-5);
  EXPECT_NEAR(r.ate_m.min, 0.069313, 1e-5);
  EXPECT_NEAR(r.ate_m.max, 3.587949, 1e-5);
}

TEST(RealData, Kitti00SptamSe3ApeMatchesEvo) {
  RSSLAM_REQUIRE_DATA("trajectory-eval-data/evo-testdata");
  const auto gt = ToInput(ReadKittiPoses(DataPath("evo-testdata/KITTI_00_gt.txt")));
  const auto est = ToInput(ReadKittiPoses(DataPath("evo-testdata/KITTI_00_SPTAM.txt")));
  EvalOptions o;
  o.association = AssociationKind::kIndex;
  o.alignment = AlignmentKind::kSE3;
  o.compute_rpe = false;
  EXPECT_NEAR(Evaluate(gt, est, o).ate_m.rmse, 3.738488, 1e-5);
}

// evaluate_ate.py / evaluate_rpe.py --fixed_delta --delta 1 --delta_unit s on freiburg1_xyz.
TEST(RealData, Freiburg1XyzAteAndRpeMatchTumScripts) {
  RSSLAM_REQUIRE_DATA("trajectory-eval-data/evo-testdata");
  const auto gt =
      ToInput(ReadTumTrajectory(DataPath("evo-testdata/freiburg1_xyz-groundtruth.txt")));
  const auto est = ToInput(ReadTumTrajectory(DataPath("evo-testdata/freiburg1_xyz-rgbdslam.txt")));
  EvalOptions o;
  o.alignment = AlignmentKind::kSE3;
  const EvalResult r = Evaluate(gt, est, o);
  EXPECT_EQ(r.pairs, 786u);
  EXPECT_NEAR(r.ate_m.rmse, 0.013473, 1e-6);
  ASSERT_TRUE(r.rpe.has_value());
  EXPECT_EQ(r.rpe->pairs.size(), 753u);
  EXPECT_NEAR(r.rpe->trans_m.rmse, 0.021217, 1e-6);
  EXPECT_NEAR(r.rpe->rot_deg.rmse, 0.934480, 1e-6);
}

// fr2_desk, ORB-SLAM's monocular keyframes against TUM's ground truth (which repeats one stamp),
// Sim(3). Expected values from tests/eval/reference_ate_sim3.py, an independent pure-Python
// computation: associate.py's pairing (|dt| < 0.02 s, smallest first, each stamp once) and
// Umeyama's closed form with scale through an SVD, not Horn's quaternion: evaluate_ate.py's
// arithmetic with a fitted scale (as ORB-SLAM's evaluate_ate_scale.py). It gives "pairs 122
// scale 2.228343751 ate_rmse 0.007899783" with --keep first and last (the keyframe nearest the
// repeated stamp pairs with the next ground-truth pose). With --no-scale it gives 0.013473468 on
// freiburg1_xyz / rgbdslam, the TUM figure of the test above.
TEST(RealData, Fr2DeskOrbKeyframesSim3AteMatchesTumArithmetic) {
  RSSLAM_REQUIRE_DATA("trajectory-eval-data/evo-testdata");
  const auto gt = ToInput(ReadTumTrajectory(DataPath("evo-testdata/fr2_desk_groundtruth.txt")));
  const auto est = ToInput(ReadTumTrajectory(DataPath("evo-testdata/fr2_desk_ORB_kf_mono.txt")));
  EvalOptions o;
  o.alignment = AlignmentKind::kSim3;
  o.compute_rpe = false;
  const EvalResult r = Evaluate(gt, est, o);
  EXPECT_EQ(r.pairs, 122u);
  EXPECT_NEAR(r.S_ref_est.scale(), 2.228343751, 1e-6);
  EXPECT_NEAR(r.ate_m.rmse, 0.007899783, 1e-8);
}

// kitti-odom-eval `eval_odom.py --align 7dof`: "ATE" is the RMSE of the position error after an
// Umeyama Sim(3) fit of the positions of the frames the result file lists (example_0 starts at
// frame 2 and lists a frame index per line).
TEST(RealData, KittiOdomEvalExample0Sim3AteMatches) {
  RSSLAM_REQUIRE_DATA("trajectory-eval-data/kitti-odom-eval");
  const struct {
    const char* seq;
    double ate;
  } cases[] = {{"09", 8.387}, {"10", 6.630}};
  for (const auto& c : cases) {
    const std::string name = std::string(c.seq) + ".txt";
    const auto gt = ToInput(ReadKittiPoses(DataPath("kitti-odom-eval/gt_poses/" + name)));
    const auto est = ToInput(ReadKittiPoses(DataPath("kitti-odom-eval/result/example_0/" + name)));
    EvalOptions o;
    o.association = AssociationKind::kIndex;
    o.alignment = AlignmentKind::kSim3;
    o.compute_rpe = false;
    const EvalResult r = Evaluate(gt, est, o);
    EXPECT_EQ(r.pairs, est.poses.size()) << c.seq;
    EXPECT_NEAR(r.ate_m.rmse, c.ate, 5e-4) << c.seq;
  }
}

}  // namespace
}  // namespace rsslam::eval
