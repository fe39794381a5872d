// Making a new keyframe's depth map from the previous keyframe's (LSD-SLAM's propagateDepth and
// createKeyFrame): forward warp with variance inflation, occlusion handling, then hole filling,
// regularisation and normalisation to mean inverse depth 1.
#pragma once

#include "rsslam/depth/options.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/geometry/sim3.h"
#include "rsslam/map/keyframe.h"

namespace rsslam::depth {

struct PropagateStats {
  int propagated = 0;       // old estimates that landed in the new image
  int colour_rejected = 0;  // ... and were dropped as photometrically inconsistent
  int occluded = 0;         // collisions resolved by keeping the closer surface
  int merged = 0;           // collisions of compatible estimates, fused
};

// Forward-warps every valid estimate of `old_kf` into new_kf->depth (which is reset), with
// T_new_old mapping old-keyframe points to the new keyframe (old keyframe units). Variance:
// σ1² = (d1/d0)⁴ σ0² + σ_p² (LSD-SLAM's propagation). No regularisation or normalisation.
// Raw rolling-shutter keyframes (Keyframe::rows, set on new_kf before, in old keyframe units):
// an old pixel's point is that of its row camera and it lands where the new keyframe's row
// camera of its row sees it, with the inverse depth along that camera's ray
// (map/keyframe_rows.h, R2 and R3).
PropagateStats PropagateDepth(const Keyframe& old_kf, const SE3& T_new_old,
                              const PropagateOptions& options, Keyframe* new_kf);

// Scales new inverse depths by s so their mean is 1 (variances by s²) and returns s (1 for an
// empty map). The keyframe's points shrink by 1/s, so its pose becomes
// S_w_kf · Sim3(I, s, 0) (see ApplyIdepthScale); poses relative to it scale their translation by s.
float NormaliseMeanIdepth(DepthMap* depth);
Sim3 ApplyIdepthScale(const Sim3& S_w_kf, float idepth_scale);

// The whole keyframe change: propagate, fill holes, regularise with occlusion removal, normalise.
// Returns the scale s of NormaliseMeanIdepth (new_kf->S_w_kf is left to the caller); the
// translational velocity of new_kf->rows, given in old keyframe units, is scaled with it.
float MakeKeyframeDepth(const Keyframe& old_kf, const SE3& T_new_old, const DepthOptions& options,
                        Keyframe* new_kf, PropagateStats* stats = nullptr);

}  // namespace rsslam::depth
