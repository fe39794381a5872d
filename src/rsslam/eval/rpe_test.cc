#include "rsslam/eval/rpe.h"

#include <gtest/gtest.h>

#include <random>

namespace rsslam::eval {
namespace {

// Poses along x at `speed` m/s turning about z at `rate` rad/s, sampled every `dt` over [0, T].
Trajectory Motion(double speed, double rate, double dt, double T, std::vector<double>* keys) {
  Trajectory traj;
  keys->clear();
  for (int i = 0; i * dt <= T + 1e-9; ++i) {
    StampedPose p;
    p.t = i * dt;
    p.T_w_c = SE3(SO3::Exp(Vec3(0, 0, rate * p.t)), Vec3(speed * p.t, 0, 0));
    traj.push_back(p);
    keys->push_back(p.t);
  }
  return traj;
}

TEST(Rpe, SpeedErrorGivesConstantTranslationError) {
  std::vector<double> kg, ke;
  const Trajectory gt = Motion(1.0, 0.0, 0.01, 10.0, &kg);
  const Trajectory est = Motion(1.05, 0.0, 0.1, 10.0, &ke);  // 5 % too fast
  const RpeResult r = ComputeRpe(kg, gt, ke, est, {});
  // i = 0..89 pair with i + 10 (1 s later); pairs reaching the last pose are skipped.
  EXPECT_EQ(r.pairs.size(), 90u);
  EXPECT_NEAR(r.trans_m.rmse, 0.05, 1e-9);
  EXPECT_NEAR(r.trans_m.std, 0.0, 1e-9);
  EXPECT_NEAR(r.rot_deg.max, 0.0, 1e-9);
  // The same with the estimate's scale corrected: no error.
  RpeOptions o;
  o.scale = 1.0 / 1.05;
  EXPECT_NEAR(ComputeRpe(kg, gt, ke, est, o).trans_m.max, 0.0, 1e-9);
}

TEST(Rpe, RateErrorGivesConstantRotationErrorInFrames) {
  std::vector<double> kg, ke;
  const Trajectory gt = Motion(0.0, 0.2, 0.1, 5.0, &kg);
  const Trajectory est = Motion(0.0, 0.22, 0.1, 5.0, &ke);
  RpeOptions o;
  o.unit = DeltaUnit::kFrames;
  o.delta = 5;  // 0.5 s
  const RpeResult r = ComputeRpe(kg, gt, ke, est, o);
  EXPECT_EQ(r.pairs.size(), 45u);  // i = 0..44 (i + 5 < 50)
  EXPECT_NEAR(r.rot_deg.mean, 0.02 * 0.5 * 180.0 / M_PI, 1e-9);
  EXPECT_NEAR(r.trans_m.max, 0.0, 1e-12);
}

TEST(Rpe, EstimatePosesFarFromAnyReferenceStampAreSkipped) {
  std::vector<double> kg, ke;
  Trajectory gt = Motion(1.0, 0.0, 0.01, 10.0, &kg);
  // Remove the reference between 4 s and 6 s: estimates there have no partner within 2 × 0.01 s.
  Trajectory gt_gap;
  std::vector<double> kg_gap;
  for (size_t i = 0; i < gt.size(); ++i) {
    if (kg[i] > 4.0 && kg[i] < 6.0) continue;
    gt_gap.push_back(gt[i]);
    kg_gap.push_back(kg[i]);
  }
  const Trajectory est = Motion(1.0, 0.0, 0.1, 10.0, &ke);
  const RpeResult r = ComputeRpe(kg_gap, gt_gap, ke, est, {});
  for (const RpePair& p : r.pairs) {
    EXPECT_FALSE(ke[p.est0] > 4.05 && ke[p.est0] < 5.95) << ke[p.est0];
    EXPECT_FALSE(ke[p.est1] > 4.05 && ke[p.est1] < 5.95) << ke[p.est1];
  }
  EXPECT_LT(r.pairs.size(), 90u);
  EXPECT_GT(r.pairs.size(), 50u);
}

TEST(FindClosestIndex, FindsTheNearestElement) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  std::vector<double> v;
  for (int i = 0; i < 200; ++i) v.push_back(u(rng));
  std::sort(v.begin(), v.end());
  for (int q = 0; q < 500; ++q) {
    const double t = u(rng) * 1.1 - 5.0;
    size_t best = 0;
    for (size_t i = 1; i < v.size(); ++i) {
      if (std::abs(v[i] - t) < std::abs(v[best] - t)) best = i;
    }
    EXPECT_EQ(FindClosestIndex(v, t), best) << t;
  }
}

}  // namespace
}  // namespace rsslam::eval
