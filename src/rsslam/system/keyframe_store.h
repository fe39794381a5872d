// The map the stages share: every keyframe in a slot (its image, depth, pose in the graph and
// bookkeeping), and the views of the current keyframe that tracking aligns against.
//
// Who writes what: the mapping stage makes keyframes and refines the current one's depth; the
// graph stage moves world poses (S_w_kf) and marks keyframes finished; tracking reads views.
// The slot list and every world pose are guarded by the store's mutex; a finished keyframe's
// depth and image are immutable, and so is a published view.
//
// Memory (MapOptions): a keyframe outside the active map is made compact (map/compact_keyframe.h)
// by the graph stage, which alone reads old keyframes while the others run, and the oldest
// compact ones go on to the store's spill file, so that memory stays bounded however long the
// run. A reader takes Full() (a restored copy) or VisitEstimates, in any form, and a
// relocalisation onto one restores it in place (Expand) while the other stages are idle.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "rsslam/map/compact_keyframe.h"
#include "rsslam/map/keyframe.h"
#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/tracking_reference.h"
#include "rsslam/util/spill_file.h"

namespace rsslam::system {

struct KeyframeSlot {
  int id = 0;
  double t_s = 0;
  Keyframe kf;                                         // kf.S_w_kf under the store's mutex
  std::shared_ptr<const TrackingReference> reference;  // rebuilt lazily after depth changes
  bool reference_dirty = true;
  int parent = -1;         // id of the keyframe it was made from (-1: the first)
  SE3 T_parent_kf;         // the pose it was tracked at in its parent, parent units
  float idepth_scale = 1;  // its depth normalisation (lengths in parent units / this scale)
  bool retired = false;    // mapping: replaced as the current keyframe once (its depth is final)
  int odometry_edge = -1;  // graph: index of the edge parent → this (-1: none)
  bool window_edge = false;  // graph: that edge is the window back end's estimate
  bool finished = false;   // graph: its Sim(3) constraints were searched
  int depth_updates = 0;   // mapping: frames that refined its depth
  bool rectified = false;  // its image is rectified (rolling-shutter modes)
  // Its image's brightness against its parent's (the tracked affine pair of the frame it was
  // made from) and against the first keyframe's, composed along the parents (relocalisation's
  // guess against any keyframe).
  AffineBrightness brightness_parent, brightness_first;

  // Compact form (kf then holds neither image nor depth; its pose, rows and frame id stay): in
  // memory, or spilled to `spill_file` (the store's).
  std::unique_ptr<const CompactKeyframe> compact;
  std::optional<SpillFile::Block> spilled;
  SpillFile* spill_file = nullptr;

  // Its tracking reference from its own pyramid (only the depth changes), built when stale (from
  // a restored copy when compact).
  const TrackingReference& Reference(const PinholeCamera& camera,
                                     const TrackingReference::Options& options);
  // The keyframe with its image and depth: itself (not owned), or restored from the compact form.
  std::shared_ptr<const Keyframe> Full() const;
  void Compact();  // frees the image pyramid, the depth map and the tracking reference
  void Expand();   // back to the full form (bit for bit: compact_keyframe.h)
  // The compact form to `file`; false (and it stays in memory) when the file cannot take it.
  bool Spill(SpillFile* file);
  bool is_compact() const { return compact || spilled; }
  // The compact form, read back from the file when spilled (is_compact() only).
  std::shared_ptr<const CompactKeyframe> Compacted() const;
  // f(x, y, idepth, idepth_var, validity, grey) for each valid pixel on every step-th row and
  // column, in either form.
  template <class F>
  void VisitEstimates(int step, F f) const;
};

template <class F>
void KeyframeSlot::VisitEstimates(int step, F f) const {
  if (is_compact()) {
    Compacted()->VisitEstimates(step, f);
    return;
  }
  const DepthMap& d = kf.depth;
  const ImageF& image = kf.frame.image(0);
  for (int y = 0; y < d.height; y += step) {
    for (int x = 0; x < d.width; x += step) {
      const int i = d.index(x, y);
      if (d.valid[i]) f(x, y, d.idepth[i], d.idepth_var[i], int{d.validity[i]}, image(x, y));
    }
  }
}

// What tracking needs of the current keyframe, immutable once made: the synchronous runner
// points it into the slot; the threaded runner publishes snapshots of the depth after every
// update, and the tracking thread builds their reference.
struct KeyframeView {
  int id = -1;
  double t_s = 0;
  std::shared_ptr<const TrackingReference> reference;  // threaded snapshot: null until built
  // idepth, idepth_var, idepth_smoothed and valid: the reference, point usage and the per-pixel
  // rectification depth read these (a snapshot leaves the mapping state out).
  std::shared_ptr<const DepthMap> depth;
  const ImagePyramid* images = nullptr;  // the keyframe's pyramid (immutable, in its slot)
  float mean_idepth = 0;
  int parent = -1;  // as in KeyframeSlot: moves the motion model into this keyframe
  SE3 T_parent_kf;
  float idepth_scale = 1;
  int depth_updates = 0;   // the keyframe decision during the bootstrap
  bool rectified = false;  // as in KeyframeSlot
  AffineBrightness brightness_parent;
};

class KeyframeStore {
 public:
  // Spilled keyframes go to an anonymous file in `spill_dir` (empty: the temporary folder).
  explicit KeyframeStore(std::string spill_dir = "") : spill_(std::move(spill_dir)) {}
  int size() const;
  KeyframeSlot* Slot(int id) const;  // ids are indices
  Sim3 PoseOf(int id) const;
  SE3 WorldPose(int id, const SE3& T_kf_f) const;  // (S_w_kf · T_kf_f) without the scale
  int Add(std::unique_ptr<KeyframeSlot> slot);     // its id
  void Clear();
  // Graph stage, after keyframe `newest_id` was made: compacts every keyframe replaced as the
  // current one (retired) more than `full_keyframes` ids older (−1: none is compacted), then
  // spills the oldest compact ones until at most `compact_in_memory` stay (−1: none is spilled).
  void CompactOutside(int newest_id, int full_keyframes, int compact_in_memory);
  size_t MemoryBytes() const;  // of the keyframes' images, depth maps and compact forms
  struct SpillStats {
    int keyframes = 0;   // spilled now
    size_t bytes = 0;    // of them, on disk
    std::string error;   // why the last keyframe that could not be spilled stayed in memory
  };
  SpillStats Spilled() const;
  // Runs f(slots) under the mutex (graph solves, trajectories, the point cloud).
  template <class F>
  auto Locked(F f) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return f(slots_);
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<KeyframeSlot>> slots_;  // index == id
  SpillFile spill_;  // written by the graph stage only (CompactOutside)
  std::string spill_error_;
};

}  // namespace rsslam::system
