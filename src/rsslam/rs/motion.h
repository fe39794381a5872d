// Camera motion during a rolling-shutter frame (thesis §3.1 "Pose interpolation").
//
// The rectifier needs the camera pose at every row time. The thesis interpolates the pose of the
// current frame relative to its keyframe from identity at the keyframe's time to the estimate at
// the frame's first-row time t_f, and extrapolates the same motion across the frame's readout
// (eqs. 3.3–3.4): constant velocity since the keyframe. Hand-held shake breaks that assumption,
// so a second source uses the local velocity from the last tracked frame instead. Both are two
// timed anchor poses; between and beyond them the pose follows SLERP on rotation and a straight
// line on the camera centre (geometry/se3.h InterpolateSlerpLinear).
//
// Poses are T_ref_c: camera-to-reference (the reference is the keyframe). Interpolating
// camera-to-reference keeps the camera centre on a straight line, which is what "linear on
// translation" means physically.
#pragma once

#include "rsslam/geometry/se3.h"

namespace rsslam::rs {

class IntraFrameMotion {
 public:
  // Pose T_ref_c at time t_a and at time t_b (t_a != t_b).
  IntraFrameMotion(double t_a_s, const SE3& T_ref_a, double t_b_s, const SE3& T_ref_b);

  // No motion: every row has pose T_ref_c.
  static IntraFrameMotion Static(const SE3& T_ref_c);

  // Thesis model: identity at the keyframe time, T_kf_f at the frame's first-row time.
  static IntraFrameMotion FromKeyframe(double t_keyframe_s, double t_first_row_s,
                                       const SE3& T_kf_f);

  // Local-velocity model: pose of the previous tracked frame and of this one (both T_kf_c).
  static IntraFrameMotion FromVelocity(double t_prev_s, const SE3& T_kf_prev,
                                       double t_first_row_s, const SE3& T_kf_f);

  // Camera-to-reference pose at time t (extrapolated outside [t_a, t_b]).
  SE3 T_ref_c(double t_s) const;

 private:
  double t_a_s_, t_b_s_;
  SE3 T_ref_a_, T_ref_b_;
};

}  // namespace rsslam::rs
