#include "rsslam/sim/trajectory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "rsslam/sim/scene.h"
#include "rsslam/testing/sim_scene.h"

namespace rsslam::sim {
namespace {

using testing::SmallBoxes;
using testing::SmallRoom;

constexpr double kDeg = M_PI / 180.0;

ContinuousTrajectory Make(MotionPreset preset, double duration, uint64_t seed = 1,
                          double speed_scale = 1.0, const Scene& scene = SmallRoom()) {
  MotionOptions o;
  o.preset = preset;
  o.duration_s = duration;
  o.seed = seed;
  o.speed_scale = speed_scale;
  return MakeTrajectory(o, scene);
}

const MotionPreset kAll[] = {MotionPreset::kSlow,  MotionPreset::kMedium, MotionPreset::kFast,
                             MotionPreset::kShake, MotionPreset::kLoop,   MotionPreset::kHandheld};

// Body angular velocity by central differences.
Vec3 AngularVelocity(const ContinuousTrajectory& T, double t, double h) {
  return (T.T_w_c(t - h).so3().Inverse() * T.T_w_c(t + h).so3()).Log() / (2 * h);
}

TEST(Trajectory, IsTwiceContinuouslyDifferentiable) {
  // Finite-difference accelerations on a fine grid change by a small fraction of their range
  // from one sample to the next: no jumps in acceleration (a C¹ spline would show them).
  const double h = 1e-3, step = 1e-4;
  for (MotionPreset p : kAll) {
    const ContinuousTrajectory T = Make(p, 6.0);
    double max_acc = 0, max_jump = 0, max_alpha = 0, max_alpha_jump = 0;
    Vec3 prev_acc = Vec3::Zero(), prev_alpha = Vec3::Zero();
    for (int i = 0; i < 10000; ++i) {
      const double t = 0.5 + i * step;
      const Vec3 acc = (T.T_w_c(t + h).translation() - 2 * T.T_w_c(t).translation() +
                        T.T_w_c(t - h).translation()) /
                       (h * h);
      const Vec3 alpha = (AngularVelocity(T, t + h, h) - AngularVelocity(T, t - h, h)) / (2 * h);
      if (i > 0) {
        max_jump = std::max(max_jump, (acc - prev_acc).norm());
        max_alpha_jump = std::max(max_alpha_jump, (alpha - prev_alpha).norm());
      }
      max_acc = std::max(max_acc, acc.norm());
      max_alpha = std::max(max_alpha, alpha.norm());
      prev_acc = acc;
      prev_alpha = alpha;
    }
    EXPECT_GT(max_acc, 0.05) << static_cast<int>(p);
    EXPECT_LT(max_jump, 0.02 * max_acc) << static_cast<int>(p);
    EXPECT_LT(max_alpha_jump, 0.02 * max_alpha) << static_cast<int>(p);
  }
}

TEST(Trajectory, PresetSpeedsAreInTheirRanges) {
  const double d = 30.0;
  const MotionStats slow = MeasureMotion(Make(MotionPreset::kSlow, d), 2e-3);
  EXPECT_NEAR(slow.mean_linear_mps, 0.3, 0.05);
  EXPECT_NEAR(slow.mean_angular_dps, 30.0, 5.0);
  const MotionStats medium = MeasureMotion(Make(MotionPreset::kMedium, d), 2e-3);
  EXPECT_NEAR(medium.mean_linear_mps, 0.6, 0.1);
  EXPECT_NEAR(medium.mean_angular_dps, 60.0, 10.0);
  const MotionStats fast = MeasureMotion(Make(MotionPreset::kFast, d), 2e-3);
  EXPECT_NEAR(fast.mean_linear_mps, 1.0, 0.15);
  EXPECT_GT(fast.max_angular_dps, 120.0);
  EXPECT_LT(fast.max_angular_dps, 230.0);
  const MotionStats shake = MeasureMotion(Make(MotionPreset::kShake, d), 2e-3);
  EXPECT_LT(shake.mean_linear_mps, 0.35);
  EXPECT_GT(shake.mean_angular_dps, 25.0);  // mostly from the high-frequency shake
  const MotionStats loop = MeasureMotion(Make(MotionPreset::kLoop, d), 2e-3);
  EXPECT_GT(loop.mean_linear_mps, 0.15);
  EXPECT_LT(loop.mean_linear_mps, 0.5);
}

TEST(Trajectory, HandheldHasTheSpeedsAndBurstsOfRecordedHandHeldMotion) {
  // TUM's hand-held recordings move 0.2–0.3 m/s and turn 12–28°/s on average, with a p95 about
  // twice the mean (30 Hz differences; fr3_teddy 28 / 55°/s). Without its turns the preset's
  // smooth drift alone turns 17°/s on average (its calibration target).
  double ratio_sum = 0, mean_sum = 0;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const ContinuousTrajectory T = Make(MotionPreset::kHandheld, 60.0, seed);
    const MotionStats m = MeasureMotion(T, 2e-3);
    const RateStats w = MeasureAngularRate(T, 2e-3);
    EXPECT_NEAR(m.mean_linear_mps, 0.27, 0.05) << seed;
    EXPECT_GT(w.mean, 18.0) << seed;
    EXPECT_LT(w.mean, 35.0) << seed;
    EXPECT_GT(w.p95 / w.mean, 1.8) << seed;
    EXPECT_LT(w.p95 / w.mean, 3.0) << seed;
    EXPECT_LT(w.max, 200.0) << seed;
    ratio_sum += w.p95 / w.mean;
    mean_sum += w.mean;
  }
  EXPECT_GT(mean_sum / 5, 22.0);
  EXPECT_LT(ratio_sum / 5, 2.5);
  EXPECT_GT(ratio_sum / 5, 2.0);
}

TEST(Trajectory, ShakeHasHighFrequencyRotation) {
  // The shake preset's angular velocity changes sign many times per second.
  const ContinuousTrajectory T = Make(MotionPreset::kShake, 10.0);
  int sign_changes = 0;
  double prev = 0;
  for (double t = 1.0; t < 9.0; t += 0.002) {
    const double w = AngularVelocity(T, t, 1e-4).x();
    if (prev * w < 0) ++sign_changes;
    prev = w;
  }
  EXPECT_GT(sign_changes / 8.0, 6.0);  // > 3 Hz oscillation about the camera's x axis
}

TEST(Trajectory, SpeedScaleScalesSpeeds) {
  const MotionStats a = MeasureMotion(Make(MotionPreset::kSlow, 20.0, 2, 1.0), 2e-3);
  const MotionStats b = MeasureMotion(Make(MotionPreset::kSlow, 10.0, 2, 2.0), 2e-3);
  EXPECT_NEAR(b.mean_linear_mps / a.mean_linear_mps, 2.0, 0.02);
  EXPECT_NEAR(b.mean_angular_dps / a.mean_angular_dps, 2.0, 0.02);
}

TEST(Trajectory, LoopReturnsToItsStart) {
  for (double d : {10.0, 30.0, 47.0}) {
    const ContinuousTrajectory T = Make(MotionPreset::kLoop, d);
    const SE3 rel = T.T_w_c(0).Inverse() * T.T_w_c(d);
    EXPECT_LT(rel.translation().norm(), 1e-9) << d;
    EXPECT_LT(rel.so3().Log().norm(), 1e-9) << d;
    // ... after going somewhere.
    double farthest = 0;
    for (double t = 0; t < d; t += 0.1)
      farthest = std::max(farthest, (T.T_w_c(t).translation() - T.T_w_c(0).translation()).norm());
    EXPECT_GT(farthest, 1.0) << d;
  }
}

TEST(Trajectory, ShortLoopKeepsSaneSpeeds) {
  // Shorter than half a lap: the nominal lap, not a lap squeezed into the clip.
  const MotionStats s = MeasureMotion(Make(MotionPreset::kLoop, 0.5), 1e-3);
  EXPECT_LT(s.max_linear_mps, 0.6);
  EXPECT_LT(s.max_angular_dps, 60.0);
}

TEST(Trajectory, StaysInTheRoomLookingAtGeometryAtSensibleDistances) {
  for (const Scene* scene : {&SmallRoom(), &SmallBoxes()}) {
    for (MotionPreset p : kAll) {
      const ContinuousTrajectory T = Make(p, 40.0, 3, 1.0, *scene);
      std::vector<double> depths;
      for (double t = 0; t <= 40.0; t += 0.1) {
        const SE3 pose = T.T_w_c(t);
        ASSERT_TRUE(scene->IsFree(pose.translation(), 0.8)) << t;
        const Vec3 lo = scene->Bounds().free_min_w, hi = scene->Bounds().free_max_w;
        ASSERT_TRUE((pose.translation().array() >= lo.array() - 1e-9).all() &&
                    (pose.translation().array() <= hi.array() + 1e-9).all());
        // The optical axis and the image corners' rays all hit geometry.
        for (const Vec3& ray : {Vec3(0, 0, 1), Vec3(0.64, 0.48, 1), Vec3(-0.64, -0.48, 1)}) {
          double dist;
          float v;
          ASSERT_TRUE(
              scene->Cast(pose.translation(), pose.so3() * ray.normalized(), 1e-3, &dist, &v));
          if (ray.x() == 0) depths.push_back(dist);
          EXPECT_GT(dist, 0.8);
        }
      }
      std::sort(depths.begin(), depths.end());
      EXPECT_GT(depths.front(), 0.8);
      EXPECT_LT(depths[depths.size() / 2], 4.0);         // median
      EXPECT_LT(depths[depths.size() * 95 / 100], 5.5);  // 95th percentile
    }
  }
}

TEST(Trajectory, SameSeedSamePathDifferentSeedDifferent) {
  const ContinuousTrajectory a = Make(MotionPreset::kMedium, 5.0, 9);
  const ContinuousTrajectory b = Make(MotionPreset::kMedium, 5.0, 9);
  const ContinuousTrajectory c = Make(MotionPreset::kMedium, 5.0, 10);
  EXPECT_EQ(a.T_w_c(2.5).matrix(), b.T_w_c(2.5).matrix());
  EXPECT_GT((a.T_w_c(2.5).translation() - c.T_w_c(2.5).translation()).norm(), 0.01);
  // A longer sequence starts with the same motion.
  const ContinuousTrajectory longer = Make(MotionPreset::kMedium, 20.0, 9);
  EXPECT_LT((longer.T_w_c(2.5).matrix() - a.T_w_c(2.5).matrix()).norm(), 1e-12);
  // Dense samples.
  const Trajectory dense = a.Sample(1000.0);
  ASSERT_EQ(dense.size(), 5001u);
  EXPECT_DOUBLE_EQ(dense[1234].t, 1.234);
  EXPECT_LT((dense[1234].T_w_c.matrix() - a.T_w_c(1.234).matrix()).norm(), 1e-12);
}

TEST(Trajectory, OptionsAreChecked) {
  MotionOptions o;
  o.speed_scale = -1.0;
  EXPECT_THROW(MakeTrajectory(o, SmallRoom()), InputError);
  o = MotionOptions{};
  o.duration_s = 0.0;
  EXPECT_THROW(MakeTrajectory(o, SmallRoom()), InputError);
}

}  // namespace
}  // namespace rsslam::sim
