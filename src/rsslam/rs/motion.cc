#include "rsslam/rs/motion.h"

#include <cmath>

#include "rsslam/util/error.h"

namespace rsslam::rs {

IntraFrameMotion::IntraFrameMotion(double t_a_s, const SE3& T_ref_a, double t_b_s,
                                   const SE3& T_ref_b)
    : t_a_s_(t_a_s), t_b_s_(t_b_s), T_ref_a_(T_ref_a), T_ref_b_(T_ref_b) {
  RSSLAM_CHECK(std::isfinite(t_a_s) && std::isfinite(t_b_s));
}

IntraFrameMotion IntraFrameMotion::Static(const SE3& T_ref_c) {
  return IntraFrameMotion(0.0, T_ref_c, 1.0, T_ref_c);
}

IntraFrameMotion IntraFrameMotion::FromKeyframe(double t_keyframe_s, double t_first_row_s,
                                                const SE3& T_kf_f) {
  if (!(t_first_row_s > t_keyframe_s)) return Static(T_kf_f);  // the keyframe itself
  return IntraFrameMotion(t_keyframe_s, SE3(), t_first_row_s, T_kf_f);
}

IntraFrameMotion IntraFrameMotion::FromVelocity(double t_prev_s, const SE3& T_kf_prev,
                                                double t_first_row_s, const SE3& T_kf_f) {
  if (!(t_first_row_s > t_prev_s)) return Static(T_kf_f);
  return IntraFrameMotion(t_prev_s, T_kf_prev, t_first_row_s, T_kf_f);
}

SE3 IntraFrameMotion::T_ref_c(double t_s) const {
  if (t_b_s_ == t_a_s_) return T_ref_b_;
  const double s = (t_s - t_a_s_) / (t_b_s_ - t_a_s_);
  return InterpolateSlerpLinear(T_ref_a_, T_ref_b_, s);
}

}  // namespace rsslam::rs
