#include "rsslam/rs/trajectory_motion.h"

#include <algorithm>

#include "rsslam/util/error.h"

namespace rsslam::rs {

SE3 PoseAt(const Trajectory& T_w_c, double t_s) {
  RSSLAM_CHECK(!T_w_c.empty());
  if (T_w_c.size() == 1) return T_w_c.front().T_w_c;
  // First sample after t_s, kept inside [1, n-1] so the segment [i-1, i] always exists.
  auto it = std::upper_bound(T_w_c.begin(), T_w_c.end(), t_s,
                             [](double t, const StampedPose& p) { return t < p.t; });
  const size_t i = std::clamp<size_t>(static_cast<size_t>(it - T_w_c.begin()), 1, T_w_c.size() - 1);
  const StampedPose& a = T_w_c[i - 1];
  const StampedPose& b = T_w_c[i];
  RSSLAM_CHECK(b.t > a.t);
  return InterpolateSlerpLinear(a.T_w_c, b.T_w_c, (t_s - a.t) / (b.t - a.t));
}

IntraFrameMotion MotionFromTrajectory(const Trajectory& T_w_c, double t_first_row_s,
                                      double t_last_row_s) {
  RSSLAM_CHECK(t_last_row_s > t_first_row_s);
  return IntraFrameMotion(t_first_row_s, PoseAt(T_w_c, t_first_row_s), t_last_row_s,
                          PoseAt(T_w_c, t_last_row_s));
}

}  // namespace rsslam::rs
