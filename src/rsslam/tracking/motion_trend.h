// The acceleration of the camera from its recent tracked poses, for the trend of the aware
// tracker's motion prior (RsSE3Tracker::Options::motion_prior_trend with
// RsMotionAnchor::accel_valid): a least-squares fit of constant acceleration to the rotation and
// the centre of several frames, all before the frame being tracked.
//
// Why not the line through two mean velocities (rs_projection.h, TrendVelocityFromAnchors): that
// target is ν_af + κ (ν_af − ν_ba), in which the frame's own pose enters with the factor 1 + κ
// (≈ 1.65 with the system's 0.1 s anchors), so a pose error of the frame being tracked is taken for
// an acceleration and extrapolated into the velocity. On medium 240 seed 1 (run seed 0) the
// frames 9–11 against the first keyframe drift in rotation about x (the mean velocity since the
// anchor 16–35°/s off the truth's with or without the trend): the two-anchor target added another
// 18–28°/s of "trend" where the true one is below 1°/s, the tracked velocity was 55–62°/s off, the
// keyframe made from frame 11 was rectified with it, and the run ended at ATE 0.176 m instead of
// 0.030 m. Here the acceleration comes from frames whose poses are fixed already; the frame's own
// pose enters only through the mean since the anchor, as without the trend.
//
// The fit (per component, in the camera of the latest frame p): with τᵢ = tᵢ − t_p,
//   φᵢ = Log(R_p_i) ≈ φ₀ + ω τᵢ + ½ α τᵢ²,   xᵢ = R_pᵀ (cᵢ − c_p) ≈ x₀ + u τᵢ + ½ a τᵢ²,
// which is exact for rotation about a fixed axis at constant angular acceleration and a centre
// at constant acceleration (cᵢ the centre in the keyframe's coordinates, keyframe units). The
// fit's rotation residual (RMS over the frames) tells whether the poses follow one smooth motion;
// beyond a threshold the result is marked as disagreeing (a relocalised frame, a jump of a bad
// frame, a keyframe change that moved the past poses), and the caller falls back to the mean.
#pragma once

#include <optional>
#include <vector>

#include "rsslam/geometry/se3.h"

namespace rsslam {

struct MotionAcceleration {
  // (a, α): the centre's acceleration (keyframe units / s²) and the angular acceleration
  // (rad / s²), both in the camera of the latest frame p.
  Vec6 accel_p = Vec6::Zero();
  SO3 R_kf_p;                   // frame p's orientation in the keyframe
  double rms_rotation_rad = 0;  // the rotation fit's residual, RMS over the frames
};

// Fits constant acceleration to frames (time in s, pose T_kf_c) in time order. Needs at least 4
// frames spanning more than 1 ms; returns nullopt otherwise.
std::optional<MotionAcceleration> FitAcceleration(const std::vector<double>& t_s,
                                                  const std::vector<SE3>& T_kf_c);

}  // namespace rsslam
