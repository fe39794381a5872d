// The tracking stage's motion model: the last two poses of the frame in the current keyframe
// (constant-velocity prediction, LSD-SLAM), and the last tracked world poses, from which the
// rolling-shutter modes take a frame's velocity over a window of recent frames.
#pragma once

#include <deque>

#include "rsslam/geometry/se3.h"
#include "rsslam/geometry/trajectory.h"

namespace rsslam::system {

class MotionModel {
 public:
  // A new map starts at the frame at t_s, written at T_w_c: identity in its keyframe.
  void Restart(double t_s, const SE3& T_w_c);
  // The pose at t_s in the current keyframe: the last one moved on by the last inter-frame
  // motion, scaled to the time step (clamped to 4 steps); the last one without two poses.
  SE3 Predict(double t_s) const;
  // A frame tracked at T_kf_f becomes the last pose.
  void Accept(double t_s, const SE3& T_kf_f);
  // Relocalised against another keyframe: the poses before no longer relate to it.
  void Forget() { have_last_ = have_prev_ = false; }
  // The keyframe asked for was made from the frame at kf_t_s, tracked at T_parent_kf in the old
  // one: the poses move into its frame and units.
  void MoveInto(const SE3& T_parent_kf, float idepth_scale, double kf_t_s);
  // A written frame's world pose (the velocity window's history; the last 16).
  void Remember(double t_s, const SE3& T_w_c);
  // The oldest remembered pose at most window_s before t_s, else the newest before it; null
  // when there is none.
  const StampedPose* Anchor(double t_s, double window_s) const;

  bool have_last() const { return have_last_; }
  const SE3& last_T_kf_f() const { return last_T_kf_f_; }

 private:
  bool have_last_ = false, have_prev_ = false;
  SE3 last_T_kf_f_, prev_T_kf_f_;
  double last_t_s_ = 0, prev_t_s_ = 0;
  std::deque<StampedPose> recent_T_w_c_;  // oldest first
};

}  // namespace rsslam::system
