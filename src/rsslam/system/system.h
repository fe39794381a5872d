// The SLAM system facade: feed frames, get poses (DESIGN.md §2; LSD-SLAM's SlamSystem without
// its globals, its three threads made explicit stages).
//
// Per frame: tracking (tracking_stage.h: the shutter strategy of the run, loss, relocalisation,
// the keyframe decision) → mapping (mapping_stage.h: refine the current keyframe's depth with the
// frame, or make it the new keyframe) → for a new keyframe the graph (graph_stage.h: the
// finished keyframe's Sim(3) constraints, loop closures, the pose-graph solve). A frame whose
// tracking is lost is reported lost, never written as tracked; the following frames try to
// relocalise against nearby keyframes. How the stages run, in one thread or three, is the
// runner's (runner.h); the stages know nothing of threads.
//
//   SystemOptions options;  options.camera = ...;  options.timing = ...;
//   System slam(options);
//   for (each frame) { FrameResult r = slam.Feed(index, t_s, undistorted_grey_image); }
//   slam.Finish();
//   Trajectory poses = slam.FrameTrajectory();  std::vector<MapPoint> map = slam.MapPoints();
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "rsslam/geometry/trajectory.h"
#include "rsslam/image/image.h"
#include "rsslam/system/experiment_hooks.h"
#include "rsslam/system/keyframe_store.h"
#include "rsslam/system/observer.h"
#include "rsslam/system/options.h"
#include "rsslam/system/stage_types.h"

namespace rsslam::system {

class GraphStage;
class MappingStage;
class Runner;
class TrackingStage;

// A semi-dense map point in world coordinates, with its grey value.
struct MapPoint {
  float x = 0, y = 0, z = 0;
  float intensity = 0;
  int keyframe_id = -1;
  float distance = 0;  // from its keyframe's camera centre, world units
};

// Which estimates make map points: those with a variance up to `max_idepth_var` and a validity
// of at least `min_validity`, on every `pixel_step`-th pixel row and column of each keyframe.
struct MapPointFilter {
  float max_idepth_var = 0.01f;
  int min_validity = 10;
  int pixel_step = 1;
};

class System {
 public:
  // options.Check() is called; the threaded runner starts its two threads here. `hooks`
  // (experiments only, synchronous runner; not owned) put ground truth into the loop.
  explicit System(const SystemOptions& options, ExperimentHooks* hooks = nullptr);
  ~System();  // joins the threads if Finish() was not called (results then incomplete)
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  // Observers are not owned and must outlive the system; add them before the first frame.
  // OnFrame comes from the caller's thread; OnKeyframe from the mapping stage's.
  void AddObserver(Observer* observer);

  // Processes one frame: `image` is grey, undistorted, of the options' camera size (another size
  // is rejected: counted and reported lost). `t_s` is the first-row time; times must increase.
  FrameResult Feed(int64_t index, double t_s, const ImageF& image);

  // End of stream: the threaded runner drains its queues and joins its threads; then the last
  // keyframe's constraints and the final pose-graph solve. Call once after the last frame; the
  // accessors below are meant for after it (or for the synchronous runner).
  void Finish();

  const SystemStats& stats() const { return stats_; }
  const SystemOptions& options() const { return options_; }
  int num_keyframes() const { return store_.size(); }
  // Heap bytes of the keyframes' images and depth maps, full and compact.
  size_t keyframe_memory_bytes() const { return store_.MemoryBytes(); }
  // The compact keyframes waiting on disk (MapOptions).
  KeyframeStore::SpillStats keyframes_spilled() const { return store_.Spilled(); }

  // Keyframe poses (camera-to-world; the Sim(3) scale dropped) at their times.
  Trajectory KeyframeTrajectory() const;
  // Every written frame's pose through its keyframe's current pose: after Finish() the
  // corrected trajectory (the poses streamed while running used the keyframe poses then).
  Trajectory FrameTrajectory() const;
  // Semi-dense points of every keyframe; estimates with a variance above `max_idepth_var` or a
  // validity below `min_validity` are left out.
  std::vector<MapPoint> MapPoints(float max_idepth_var = 0.01f, int min_validity = 10) const;
  // The same one at a time, keyframe by keyframe (a long run's map need not fit in one vector).
  void VisitMapPoints(const std::function<void(const MapPoint&)>& f,
                      const MapPointFilter& filter = {}) const;
  // The image tracking and depth used for the last frame (rectified in rolling-shutter modes).
  const ImageF& last_processed_image() const;

  // Bootstrap replay (bootstrap_replay.h): the depth of the newest keyframe that still sees the
  // first keyframe's view, carried into the first keyframe's image (propagation, hole filling,
  // regularisation, as a new keyframe), from the newest keyframe whose carried estimates number
  // at least `min_coverage` times the first keyframe's own (else the first keyframe's own
  // depth). Nullopt before the first frame or after a re-initialisation. Synchronous runner, or
  // after Finish().
  struct CarriedDepth {
    DepthMap depth;
    int from_keyframe = 0;  // id of the keyframe it comes from
    double coverage = 1;    // its estimates over the first keyframe's own
  };
  std::optional<CarriedDepth> DepthInFirstKeyframe(double min_coverage) const;
  // Before the first frame: the first keyframe starts from `depth` (of the camera's size;
  // InputError otherwise) instead of the random depth, and the bootstrap's allowances are
  // skipped. A re-initialisation later starts from random depth as usual.
  void SetInitialDepth(DepthMap depth);

 private:
  FrameResult StartMap(int64_t index, double t_s, const ImageF& image);
  FrameResult Restart(int64_t index, double t_s, const ImageF& image);  // re-initialisation
  void Relocalise(double t_s, const ImageF& image, FrameResult* r);
  void SyncView();
  void KeyframeMade(int id, double t_s);
  void Notify(const FrameResult& r);

  SystemOptions options_;
  depth::DepthOptions mapping_depth_;  // options_.depth with the runner's thread count
  ExperimentHooks no_hooks_;
  SystemStats stats_;
  KeyframeStore store_;
  std::unique_ptr<TrackingStage> tracking_;
  std::unique_ptr<MappingStage> mapping_;
  std::unique_ptr<GraphStage> graph_;
  std::unique_ptr<Runner> runner_;  // last: its threads use the stages
  std::vector<Observer*> observers_;
  std::optional<DepthMap> initial_depth_;  // SetInitialDepth's, for the first map
  bool finished_ = false;
};

}  // namespace rsslam::system
