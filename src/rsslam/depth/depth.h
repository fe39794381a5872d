// depth/: LSD-SLAM's semi-dense mapping for one keyframe at a time (thesis eqs. 2.18–2.21).
//
//   InitRandomDepth / InitDepthFromGroundTruth   first keyframe (init.h)
//   UpdateDepth(frame, T_f_kf, options, &kf)     stereo + fusion + regularisation per frame
//                                                (depth_update.h; ObserveDepth = stereo only)
//   MakeKeyframeDepth(old, T_new_old, ..., &new) propagate, fill, regularise, normalise → scale s;
//                                                new S_w_kf = ApplyIdepthScale(S_w_kf, s)
//   NeedNewKeyframe / PointUsage / KeyframeScore keyframe selection (keyframe_selection.h)
//
// Promises: every tunable is in DepthOptions / KeyframeSelectionOptions (options.h); results do
// not depend on options.num_threads; a frame without parallax changes nothing.
#pragma once

#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/init.h"
#include "rsslam/depth/keyframe_selection.h"
#include "rsslam/depth/options.h"
#include "rsslam/depth/propagate.h"
#include "rsslam/depth/regularize.h"
#include "rsslam/depth/stereo.h"
