#include "rsslam/system/motion_model.h"

#include <algorithm>

namespace rsslam::system {

void MotionModel::Restart(double t_s, const SE3& T_w_c) {
  have_last_ = true;
  have_prev_ = false;
  last_T_kf_f_ = SE3();
  last_t_s_ = t_s;
  recent_T_w_c_.clear();
  Remember(t_s, T_w_c);
}

SE3 MotionModel::Predict(double t_s) const {
  if (!have_last_) return SE3();
  if (!have_prev_ || !(last_t_s_ > prev_t_s_)) return last_T_kf_f_;
  const Vec6 xi = (prev_T_kf_f_.Inverse() * last_T_kf_f_).Log();
  const double ratio = (t_s - last_t_s_) / (last_t_s_ - prev_t_s_);
  return last_T_kf_f_ * SE3::Exp(std::clamp(ratio, 0.0, 4.0) * xi);
}

void MotionModel::Accept(double t_s, const SE3& T_kf_f) {
  if (have_last_) {
    prev_T_kf_f_ = last_T_kf_f_;
    prev_t_s_ = last_t_s_;
    have_prev_ = true;
  }
  last_T_kf_f_ = T_kf_f;
  last_t_s_ = t_s;
  have_last_ = true;
}

void MotionModel::MoveInto(const SE3& T_parent_kf, float idepth_scale, double kf_t_s) {
  // The frame the keyframe was made from is identity in it; in the threaded runner later
  // frames may have been tracked against the parent meanwhile.
  const SE3 T_new_old = T_parent_kf.Inverse();
  auto to_new = [&](const SE3& T_old_x) {
    SE3 T = T_new_old * T_old_x;
    T.translation() /= idepth_scale;
    return T;
  };
  prev_T_kf_f_ = to_new(prev_T_kf_f_);
  last_T_kf_f_ = last_t_s_ == kf_t_s ? SE3() : to_new(last_T_kf_f_);
}

void MotionModel::Remember(double t_s, const SE3& T_w_c) {
  recent_T_w_c_.push_back({t_s, T_w_c});
  while (recent_T_w_c_.size() > 16) recent_T_w_c_.pop_front();
}

const StampedPose* MotionModel::Anchor(double t_s, double window_s) const {
  for (const StampedPose& p : recent_T_w_c_) {
    if (p.t < t_s && t_s - p.t <= window_s) return &p;
  }
  if (!recent_T_w_c_.empty() && recent_T_w_c_.back().t < t_s) return &recent_T_w_c_.back();
  return nullptr;
}

}  // namespace rsslam::system
