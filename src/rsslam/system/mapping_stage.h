// The mapping stage (system.h): refines the current keyframe's depth with each tracked frame
// (small-baseline stereo, eqs. 2.18–2.21), or makes the frame a new keyframe (propagation,
// normalisation to mean inverse depth 1) and hands the graph stage its odometry edge; and makes
// views of the current keyframe for tracking.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "rsslam/system/experiment_hooks.h"
#include "rsslam/system/keyframe_store.h"
#include "rsslam/system/options.h"
#include "rsslam/system/stage_types.h"
#include "rsslam/system/window_backend.h"

namespace rsslam::system {

class MappingStage {
 public:
  // `depth`: the depth options of this stage (the runner sets its thread count).
  MappingStage(const SystemOptions& options, const depth::DepthOptions& depth, KeyframeStore* store,
               SystemStats* stats, ExperimentHooks* hooks);

  // The first keyframe of a map, at the world pose T_w_c: `seeded` depth (converged already,
  // of the camera's size) or LSD-SLAM's random one. Its id.
  int StartMap(int64_t index, double t_s, const ImageF& image, const SE3& T_w_c,
               std::optional<DepthMap> seeded);

  struct Outcome {
    int keyframe_id = -1;           // the keyframe the frame is expressed in now
    std::optional<GraphJob> graph;  // a keyframe was made: its edge, the keyframe it finished
    bool depth_changed = false;     // the current keyframe's depth was refined
  };
  Outcome Map(MappingJob& job);

  int current() const { return current_; }
  // Relocalisation (the stages are idle): the window's keyframes are not continued.
  void SetCurrent(int id) {
    current_ = id;
    if (window_) window_->Reset();
  }
  // A view of the current keyframe. `snapshot` false (synchronous): with its tracking
  // reference, pointing into the slot. true (threaded): a copy of the depth arrays tracking
  // reads, without a reference (the tracking thread builds it), in a recycled buffer.
  std::shared_ptr<const KeyframeView> View(bool snapshot);

 private:
  // A keyframe from the tracked frame (its processed image, brightness against the current
  // keyframe's and, in aware mode, its raw frame for the window back end) at T_kf_f.
  GraphJob MakeKeyframe(const MappingJob& tracked, const SE3& T_kf_f);
  void Refine(MappingJob& job, const SE3& T_kf_f, KeyframeSlot* slot, Outcome* out);
  std::shared_ptr<DepthMap> SnapshotBuffer();

  const SystemOptions& options_;
  const depth::DepthOptions depth_;
  KeyframeStore* store_;
  SystemStats* stats_;
  ExperimentHooks* hooks_;
  int current_ = -1;                       // id of the keyframe being refined
  std::unique_ptr<WindowBackend> window_;  // the window back end, else null
  // Threaded: the snapshots' depth buffers, reused once no view holds them.
  std::vector<std::shared_ptr<DepthMap>> snapshot_buffers_;
};

}  // namespace rsslam::system
