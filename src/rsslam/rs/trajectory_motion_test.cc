#include "rsslam/rs/trajectory_motion.h"

#include <gtest/gtest.h>

namespace rsslam::rs {
namespace {

// A screw motion sampled every 0.1 s: between and beyond the samples PoseAt must follow SLERP
// on rotation and a straight line on the camera centre.
TEST(TrajectoryMotion, PoseAtInterpolatesAndExtrapolatesTheNearestSegment) {
  Trajectory traj;
  for (int k = 0; k < 4; ++k) {
    const double t = 0.1 * k;
    traj.push_back({t, SE3(SO3::Exp(Vec3(0, 0.5 * t, 0)), Vec3(t, 0, 2 * t))});
  }
  for (double t : {0.05, 0.17, 0.3, 0.33, -0.05}) {
    const SE3 T = PoseAt(traj, t);
    EXPECT_NEAR((T.translation() - Vec3(t, 0, 2 * t)).norm(), 0, 1e-12) << t;
    EXPECT_NEAR((T.so3().Log() - Vec3(0, 0.5 * t, 0)).norm(), 0, 1e-12) << t;
  }
  const Trajectory one = {{1.0, SE3(SO3::Exp(Vec3(0.1, 0, 0)), Vec3(1, 2, 3))}};
  EXPECT_NEAR((PoseAt(one, 7.0).translation() - Vec3(1, 2, 3)).norm(), 0, 1e-15);

  const IntraFrameMotion m = MotionFromTrajectory(traj, 0.12, 0.15);
  EXPECT_NEAR((m.T_ref_c(0.135).translation() - Vec3(0.135, 0, 0.27)).norm(), 0, 1e-12);
}

}  // namespace
}  // namespace rsslam::rs
