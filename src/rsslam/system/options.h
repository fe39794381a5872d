// The Options tree of the whole system: every tunable, with its commented default, in one nested
// struct that apps/ fills from flags and files and writes into summary.json.
#pragma once

#include <cstdint>
#include <string>

#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/depth/options.h"
#include "rsslam/optim/pose_graph.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/tracking_recovery.h"
#include "rsslam/tracking/tracking_reference.h"

namespace rsslam::system {

enum class RollingShutterMode {
  kOff,               // treat every frame as global shutter (plain LSD-SLAM)
  kRectifyRotation,   // rectify rows with the rotation-only model (eq. 3.2)
  kRectify,           // rectify rows with rotation + plane-induced translation (eq. 3.5)
};
const char* ToString(RollingShutterMode mode);
RollingShutterMode ParseRollingShutterMode(const std::string& s);  // InputError if unknown

enum class RsMotionSource {
  kKeyframe,  // thesis: interpolate from identity at the keyframe to the prediction at t_f
  kVelocity,  // interpolate between the previous tracked frame and the prediction at t_f
};
const char* ToString(RsMotionSource source);
RsMotionSource ParseRsMotionSource(const std::string& s);

struct RollingShutterOptions {
  RollingShutterMode mode = RollingShutterMode::kOff;
  RsMotionSource motion = RsMotionSource::kKeyframe;
  // Rectify → track, then rectify again with the tracked pose and re-track this many extra times
  // (0 = rectify once with the prediction, the thesis' scheme).
  int extra_iterations = 1;
  // Velocity source: the velocity is taken from the oldest tracked frame at most this long
  // before the current one. After the bootstrap one frame (at 30 Hz) follows rotation bursts;
  // during the bootstrap the poses tracked against the random depth are noisy and a one-frame
  // velocity makes rectification and tracking feed back into each other (System::Rectify), so
  // four frames are used there.
  double velocity_window_s = 0.04;
  double bootstrap_velocity_window_s = 0.134;
  rs::RectifierOptions rectifier;  // plane depth 1 = the keyframe's mean depth (keyframe units)
  void Check() const;
};

struct RelocalisationOptions {
  int max_candidates = 5;   // keyframes tried per lost frame, nearest to the last good pose first
  void Check() const;
};

struct SystemOptions {
  PinholeCamera camera;           // pinhole camera of the (undistorted) input images
  RollingShutterTiming timing;    // from the calibration (t_r = 0: global shutter)
  uint64_t seed = 0;              // random initial depth of the first keyframe (LSD-SLAM)
  TrackingReference::Options reference;
  SE3Tracker::Options tracking;
  RecoveryOptions recovery;
  depth::DepthOptions depth;
  depth::KeyframeSelectionOptions keyframes;
  optim::PoseGraphOptions pose_graph;
  RollingShutterOptions rolling_shutter;
  RelocalisationOptions relocalisation;
  // Frames after (re)initialisation during which low tracking quality is not reported as loss:
  // the random initial depth has to converge first (LSD-SLAM's bootstrap).
  int bootstrap_frames = 20;
  void Check() const;  // throws InputError
};

}  // namespace rsslam::system
