// How the stages run (RunnerOptions): the runner alone owns threads, queues and the waits
// between the stages; the stages are plain objects.
//
// Synchronous: every stage in the caller's thread, in order: bit-reproducible for a seed.
// Threaded: tracking in the caller's thread, mapping and graph optimisation in a thread each,
// joined by bounded queues closed at the end of the stream. Tracking never waits for the depth
// update of the frame it just tracked: it tracks against the last view mapping published (one
// after every depth update) and goes on. It waits only (a) while more than
// RunnerOptions::max_mapping_lag_frames frames are not yet mapped, (b) after requesting a new
// keyframe, until it is made (frames tracked on against the old keyframe, already at the edge of
// its view, lose accuracy), and (c) before a relocalisation or a new map, until mapping and graph
// are idle. With no lag bound (−1) a full mapping queue drops its oldest depth update (counted
// in SystemStats::depth_dropped_queue_full); a keyframe request is never dropped. The graph
// thread runs behind mapping: a keyframe made during a solve keeps its pose relative to its
// parent. In lockstep (lag 0) and without loop closure it gives the synchronous runner's
// trajectory bit for bit (threaded_runner_test.cc).
#pragma once

#include <functional>
#include <memory>

#include "rsslam/system/graph_stage.h"
#include "rsslam/system/mapping_stage.h"
#include "rsslam/system/observer.h"

namespace rsslam::system {

class Runner {
 public:
  virtual ~Runner() = default;
  // The view tracking should align against now; null while it is `current`'s.
  virtual std::shared_ptr<const KeyframeView> LatestView(const KeyframeView* current) = 0;
  // Hands a tracked frame's job to mapping. `r`: the frame's result (a keyframe made from it
  // sets its keyframe_id); `tracked_against`: the id of the view it was tracked against.
  virtual void Dispatch(MappingJob job, int tracked_against, FrameResult* r) = 0;
  // Returns once mapping and graph have nothing left to do.
  virtual void WaitIdle() = 0;
  // The current keyframe was set outside mapping (a new map, a relocalisation; the stages are
  // idle): tracking's next view is of it.
  virtual void PublishCurrent() = 0;
  // End of stream: drains the queues and joins the threads (rethrows a worker's exception).
  virtual void Finish() = 0;
};

// A keyframe was made: (id, first-row time); called from the mapping stage's thread.
using KeyframeMade = std::function<void(int id, double t_s)>;

std::unique_ptr<Runner> MakeRunner(const SystemOptions& options, KeyframeStore* store,
                                   MappingStage* mapping, GraphStage* graph, SystemStats* stats,
                                   KeyframeMade on_keyframe);

}  // namespace rsslam::system
