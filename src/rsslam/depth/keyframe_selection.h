// When to make a new keyframe (LSD-SLAM's closeness score): weighted distance, i.e. translation
// to the keyframe times its mean inverse depth, and usage, the fraction of the keyframe's points
// still visible in the frame. Besides it, DSO's residual rule: the tracking cost against the
// first frame's on the keyframe.
#pragma once

#include "rsslam/camera/pinhole.h"
#include "rsslam/depth/options.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/map/depth_map.h"

namespace rsslam::depth {

// Fraction of valid keyframe points that project inside the frame, in front of it (0 if none).
float PointUsage(const DepthMap& depth, const PinholeCamera& camera, const SE3& T_f_kf);

// (w_d |t_f_kf| mean_idepth)² + (w_u (1 − usage))².
float KeyframeScore(const SE3& T_f_kf, float mean_idepth, float usage,
                    const KeyframeSelectionOptions& options);

bool NeedNewKeyframe(const SE3& T_f_kf, float mean_idepth, float usage,
                     const KeyframeSelectionOptions& options);

// DSO's residual rule: the frame's tracking cost has risen past cost_factor times that of the
// first frame tracked on the keyframe, so the keyframe no longer explains the image (never when
// cost_factor is 0).
bool TrackingCostRose(double final_cost, double first_final_cost,
                      const KeyframeSelectionOptions& options);

}  // namespace rsslam::depth
