// How the tracking stage handles a frame's shutter, chosen once at construction from
// RollingShutterOptions::mode (MakeShutterStrategy):
//   global shutter  track the image as it is (LSD-SLAM; also every mode's bootstrap);
//   rectify         move each row to the first-row pose with the predicted intra-frame motion
//                   (eqs. 3.1–3.5), track, rectify again with the tracked pose and track again;
//   aware           track the raw frame's first-row pose and velocity with the row in the
//                   residual (tracking/rs_se3_tracker.h), then rectify it with that motion for
//                   new keyframes; the depth update searches the raw rows (depth/row_stereo.h).
#pragma once

#include <cstdint>
#include <memory>

#include "rsslam/map/frame.h"
#include "rsslam/system/experiment_hooks.h"
#include "rsslam/system/keyframe_store.h"
#include "rsslam/system/motion_model.h"
#include "rsslam/system/options.h"
#include "rsslam/tracking/se3_tracker.h"

namespace rsslam::system {

// One frame and what tracking knows when it arrives.
struct FrameInput {
  int64_t index = 0;
  double t_s = 0;
  const ImageF* raw = nullptr;
  const KeyframeView* view = nullptr;  // tracked against; its reference is built
  Sim3 S_w_kf;                         // the view's keyframe in the world, now
  SE3 T_kf_pred;                       // predicted pose (MotionModel)
  double cost_limit = 0;               // the tracker's loss limit (TrackingOptions)
  AffineBrightness affine;             // brightness guess
  const MotionModel* motion = nullptr;
};

// The frame tracked, and what mapping needs of it.
struct TrackedFrame {
  SE3TrackingResult tracking;
  bool needed_recovery = false;  // an alternative initial guess was needed
  ImageF processed;              // what a new keyframe is made of (empty when lost)
  Frame frame;                   // processed's pyramid and gradients (the depth update)
  bool raw_rows = false;         // the depth update searches the raw frame with `velocity`
  Vec6 velocity = Vec6::Zero();  // aware: first-row camera, keyframe units per second
  double rectify_s = 0, track_s = 0;
};

class ShutterStrategy {
 public:
  virtual ~ShutterStrategy() = default;
  virtual TrackedFrame Track(const FrameInput& in) = 0;
  // Whether its images are rectified: a raw keyframe is replaced once rectification starts.
  virtual bool rectifies() const = 0;
};

// Global shutter when the mode is off or the camera has no readout time.
std::unique_ptr<ShutterStrategy> MakeShutterStrategy(const SystemOptions& options,
                                                     ExperimentHooks* hooks);
// The global-shutter strategy (every mode's bootstrap).
std::unique_ptr<ShutterStrategy> MakeGlobalShutterStrategy(const SystemOptions& options);

}  // namespace rsslam::system
