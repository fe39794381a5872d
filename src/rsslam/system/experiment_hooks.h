// The one seam through which experiments put ground truth into the loop (experiments/, `rsslam
// lab oracle`): to find what limits an estimate, replace it by the truth in one place at a time.
// The system calls these at fixed points; the default does nothing, and a run without hooks is
// the product's run. Hooks run in the stage that calls them (synchronous runner only: they may
// keep state without locks).
#pragma once

#include <optional>

#include "rsslam/geometry/se3.h"
#include "rsslam/image/image.h"
#include "rsslam/map/depth_map.h"

namespace rsslam::system {

// A keyframe's depth at a point of its life.
enum class DepthEvent {
  kMade,      // a new keyframe's propagated depth (or the first keyframe's seeded depth)
  kUpdated,   // after a depth update refined it
  kReplaced,  // final: a newer keyframe replaced it
};

class ExperimentHooks {
 public:
  virtual ~ExperimentHooks() = default;
  // The depth of keyframe `id` (made at first-row time t_s) may be read, or replaced in place
  // (same size and units).
  virtual void OnKeyframeDepth(int /*id*/, double /*t_s*/, DepthEvent /*event*/,
                               DepthMap* /*depth*/) {}
  // A new keyframe's image: `image` is what the system made of the raw frame (rectified in
  // rolling-shutter modes) and may be replaced.
  virtual void OnKeyframeImage(double /*t_s*/, const ImageF& /*raw*/, ImageF* /*image*/) {}
  // Rectify modes: the frame at t_s rectified by the experiment (e.g. with the true motion)
  // instead of with the predicted motion; nullopt: the system's own.
  virtual std::optional<ImageF> Rectify(double /*t_s*/, const ImageF& /*raw*/) {
    return std::nullopt;
  }
  // Aware mode: a velocity (first-row camera, the keyframe's units per second) to hold while the
  // pose is tracked, given the keyframe's depth for the units; nullopt: estimated.
  virtual std::optional<Vec6> HeldVelocity(double /*t_s*/, int /*keyframe_id*/,
                                           double /*keyframe_t_s*/,
                                           const DepthMap& /*keyframe_depth*/) {
    return std::nullopt;
  }
};

}  // namespace rsslam::system
