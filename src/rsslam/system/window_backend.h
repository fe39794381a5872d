// The window back end in the system (SystemOptions::backend, window/window.h): after each new
// keyframe the one it replaced enters the window with its final depth-filter estimates as points,
// the new one enters as a frame, the window is optimised and its oldest keyframe marginalised
// beyond the window's size; the pose graph takes the refined poses of consecutive keyframes.
#pragma once

#include <memory>
#include <vector>

#include "rsslam/optim/pose_graph.h"
#include "rsslam/system/keyframe_store.h"
#include "rsslam/system/options.h"
#include "rsslam/window/window.h"

namespace rsslam::system {

class WindowBackend {
 public:
  explicit WindowBackend(const SystemOptions& options);

  // Keyframe `made` was made from `old` (its final depth) at S_old_made (old's units). The
  // pose-graph edges of every pair of consecutive keyframes in the window, at their refined
  // poses and with their marginal information.
  std::vector<optim::PoseGraphEdge> OnKeyframe(const KeyframeSlot& old, const Sim3& S_w_old,
                                               const KeyframeSlot& made, const Sim3& S_old_made);
  // A new map or a relocalisation: the keyframes tracked next do not continue the window's.
  void Reset() { window_.reset(); }

 private:
  // The window's pose of frame i as a Sim(3) from its keyframe's units.
  Sim3 PoseOf(int i) const;
  std::vector<optim::PoseGraphEdge> Edges();
  // Whether the window's pose of the newest keyframe relative to the one before it stays within
  // WindowOptions::max_edge_change_* of the tracking's.
  bool AgreesWithTracking(const Sim3& S_old_made) const;

  const SystemOptions& options_;
  std::unique_ptr<window::Window> window_;
};

}  // namespace rsslam::system
