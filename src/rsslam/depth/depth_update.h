// Refining a keyframe's depth map from one later frame with a known relative pose (LSD-SLAM's
// updateKeyframe): epipolar stereo per candidate pixel, Kalman fusion with the prior, validity
// counting and outlier handling, then regularisation and hole filling.
#pragma once

#include <vector>

#include "rsslam/depth/options.h"
#include "rsslam/depth/row_stereo.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/map/keyframe.h"

namespace rsslam::depth {

struct UpdateStats {
  bool skipped_no_baseline = false;  // the frame offered too little parallax; nothing changed
  int candidates = 0;                // pixels with |∇I_kf| ≥ min_gradient that were tried
  int created = 0;                   // new estimates
  int fused = 0;                     // observations fused into a prior
  int outliers = 0;                  // observations inconsistent with the prior (variance inflated)
  int no_match = 0;                  // searches without an acceptable match
  int not_usable = 0;                // geometry gave no information (incl. ambiguous, out of image)
  int invalidated = 0;               // estimates dropped because their variance grew past max_var
  int waiting = 0;                   // converged pixels skipping this frame (stereo_skip)
  int row_researches = 0;  // raw rolling-shutter frames: searches repeated in the match's row
};

// Mean inverse depth over valid pixels (1 for an empty map).
float MeanIdepth(const DepthMap& depth);

// True when the frame gives a mean parallax of at least options.min_mean_parallax_px.
bool HasEnoughBaseline(const SE3& T_f_kf, float mean_idepth, const PinholeCamera& camera,
                       const DepthOptions& options);

// Among candidate frames (T_f_kf of each, oldest first), the newest that has enough baseline;
// -1 if none does (skip them all).
int ChooseStereoReference(const std::vector<SE3>& T_f_kf, float mean_idepth,
                          const PinholeCamera& camera, const DepthOptions& options);

// One stereo update of kf->depth from `frame` (T_f_kf: keyframe → frame, in keyframe units; a
// raw rolling-shutter keyframe, Keyframe::rows, is searched from its row cameras), followed by hole
// filling and regularisation when options.regularize says so. Deterministic for any
// options.num_threads.
UpdateStats UpdateDepth(const Frame& frame, const SE3& T_f_kf, const DepthOptions& options,
                        Keyframe* kf, const StereoBrightness& brightness = {});

// The stereo and fusion step alone (what the benchmark times).
UpdateStats ObserveDepth(const Frame& frame, const SE3& T_f_kf, const DepthOptions& options,
                         Keyframe* kf, const StereoBrightness& brightness = {});

// UpdateDepth from a raw rolling-shutter frame (level-0 image of the keyframe's size) with the
// motion over its readout: each pixel's search uses the pose of the row of its match
// (row_stereo.h). The keyframe is a global-shutter (rectified) image, or a raw one whose pixels
// look from their row cameras (Keyframe::rows, map/keyframe_rows.h).
UpdateStats UpdateDepthRows(const ImageF& raw_image, const RowMotion& motion,
                            const DepthOptions& options, Keyframe* kf,
                            const StereoBrightness& brightness = {});
UpdateStats ObserveDepthRows(const ImageF& raw_image, const RowMotion& motion,
                             const DepthOptions& options, Keyframe* kf,
                             const StereoBrightness& brightness = {});

}  // namespace rsslam::depth
