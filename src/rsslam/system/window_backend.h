// The window back end in the system (SystemOptions::backend, window/window.h): after each new
// keyframe the one it replaced enters the window with its final depth-filter estimates as points,
// the new one enters as a frame, the window is optimised and its oldest keyframe marginalised
// beyond the window's size; the pose graph takes the refined poses of consecutive keyframes, and
// the points the new keyframe observes correct its depth (window/depth_correction.h).
// In `aware` mode the window's frames are the keyframes' raw rolling-shutter images at their
// tracked velocities, every residual at its rows' poses (DSORS), so the window's poses do not
// inherit the keyframes' rectification.
#pragma once

#include <memory>
#include <vector>

#include "rsslam/optim/pose_graph.h"
#include "rsslam/system/keyframe_store.h"
#include "rsslam/system/options.h"
#include "rsslam/window/window.h"

namespace rsslam::system {

// A new keyframe's raw rolling-shutter frame (aware mode): its image and its tracked velocity
// (first-row camera, the keyframe it was tracked against's units per second).
struct RawKeyframeFrame {
  const ImageF* image = nullptr;
  Vec6 velocity = Vec6::Zero();
};

class WindowBackend {
 public:
  explicit WindowBackend(const SystemOptions& options);

  // Keyframe `made` was made from `old` (its final depth) at S_old_made (old's units). The
  // pose-graph edges of every pair of consecutive keyframes in the window, at their refined
  // poses and with their marginal information; `made`'s depth, the one its frames are tracked
  // against, corrected by the window's points (window/depth_correction.h).
  std::vector<optim::PoseGraphEdge> OnKeyframe(const KeyframeSlot& old, const Sim3& S_w_old,
                                               KeyframeSlot& made, const Sim3& S_old_made,
                                               const RawKeyframeFrame& made_raw = {});
  int64_t solves() const { return solves_; }
  int64_t rejected() const { return rejected_; }  // solves that failed AgreesWithTracking
  int64_t depth_corrections() const { return depth_corrections_; }  // CorrectNewestDepth applied

  // A new map or a relocalisation: the keyframes tracked next do not continue the window's.
  void Reset() {
    window_.reset();
    raw_frames_.clear();
  }

 private:
  // The window's pose of frame i as a Sim(3) from its keyframe's units.
  Sim3 PoseOf(int i) const;
  std::vector<optim::PoseGraphEdge> Edges();
  // Whether the window's pose of the newest keyframe relative to the one before it stays within
  // WindowOptions::max_edge_change_* of the tracking's.
  bool AgreesWithTracking(const Sim3& S_old_made) const;
  // The newest frame's depth (`made`'s) corrected by the points the window sees it observe.
  void CorrectNewestDepth(DepthMap* depth);

  // Adds `old` (absent after a reset) with its image; false when its raw frame is unknown.
  bool AddOld(const KeyframeSlot& old, const Sim3& S_w_old);
  // Points of window frame `host` from keyframe `kf`'s final depth (in its raw rows when raw).
  void AddPoints(int host, const KeyframeSlot& kf);
  // The raw frame of a keyframe in (or entering) the window, in its own units.
  struct RawFrame {
    int id = -1;
    ImageF image;
    Vec6 velocity = Vec6::Zero();  // as tracked: the rectification's, which its depth is in
  };
  const RawFrame* FindRaw(int id) const;
  // Keeps the raw frames of the window's keyframes and of keyframe `id`, the newest's image only.
  void ForgetRawFramesBut(int id);

  const SystemOptions& options_;
  const bool raw_;  // aware mode with a rolling shutter: raw frames at their tracked velocities
  std::unique_ptr<window::Window> window_;
  std::vector<RawFrame> raw_frames_;  // the window's frames' and the newest keyframe's
  int64_t solves_ = 0, rejected_ = 0, depth_corrections_ = 0;
};

}  // namespace rsslam::system
