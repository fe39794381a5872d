// The graph stage (system.h): a finished keyframe's Sim(3) constraints to its parent and to
// nearby keyframes (loop closures; loop/constraints.h), and the pose-graph solve, which moves
// keyframe world poses in the store (optim/pose_graph.h).
#pragma once

#include <deque>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "rsslam/loop/constraints.h"
#include "rsslam/optim/pose_graph.h"
#include "rsslam/system/keyframe_store.h"
#include "rsslam/system/options.h"
#include "rsslam/system/stage_types.h"

namespace rsslam::system {

class GraphStage {
 public:
  GraphStage(const SystemOptions& options, KeyframeStore* store, SystemStats* stats);

  // A map started with keyframe `id` (the gauge).
  void StartMap(int id);
  // A new keyframe: its odometry edge, then the finished keyframe's constraints and (maybe) a
  // solve. `more_waiting`: more jobs are queued behind this one (threaded), so the solve waits
  // for the last of them: a graph stage that fell behind catches up instead of solving a graph
  // about to change.
  void Process(const GraphJob& job, bool more_waiting = false);
  // End of the run: the last keyframe's constraints (a return to the start is found here at the
  // latest), then the final solve.
  void Finish(int last_id, std::shared_ptr<const TrackingReference> last_reference);
  void Reset();  // a new map (re-initialisation)

 private:
  // `reference`: the slot's clean tracking reference when the caller has one (else built).
  void FinishKeyframe(KeyframeSlot& slot, std::shared_ptr<const TrackingReference> reference,
                      bool solve = true);
  void AddConstraint(KeyframeSlot& a, KeyframeSlot& b, const loop::KeyframeAlignmentData& db,
                     bool to_parent, bool* loop_closed);
  // A finished keyframe's alignment data, from the cache or built (and cached).
  std::shared_ptr<const loop::KeyframeAlignmentData> AlignmentData(
      const KeyframeSlot& slot, std::shared_ptr<const TrackingReference> reference = nullptr);
  // The solve after a keyframe moves the newest LoopOptions::active_keyframes keyframes and
  // holds the rest; the whole graph (all but the gauge) is solved instead when `whole`, or when
  // a constraint into the held part still disagrees with the solved poses (HeldPartDisagrees).
  void Optimise(bool whole);
  // Moves the keyframes from `first_movable` on except the gauge, in at most `max_iterations`
  // (else pose_graph.max_iterations); false if the solve failed.
  bool Solve(int first_movable, int gauge, std::map<int, Sim3>* poses,
             int max_iterations = 0) const;
  int FirstActive() const;  // the oldest keyframe id a solve after a keyframe moves
  // Whether a constraint added since the last solve with an end in the held part disagrees
  // with `poses` beyond its own uncertainty (χ², 99 %).
  bool HeldPartDisagrees(const std::map<int, Sim3>& poses) const;
  // The window back end's edges: each replaces its pair's odometry (or earlier window) edge.
  void ApplyWindowEdges(const std::vector<optim::PoseGraphEdge>& window_edges);

  const SystemOptions& options_;
  KeyframeStore* store_;
  SystemStats* stats_;
  std::vector<optim::PoseGraphEdge> edges_;
  int newest_in_graph_ = -1;  // newest keyframe id the graph has an edge or the gauge for
  int finished_since_optimisation_ = 0;
  bool loop_closed_since_optimisation_ = false;
  std::vector<int> held_edges_;  // edges_ indices of those constraints (HeldPartDisagrees)
  // Alignment data of recently used finished keyframes, most recent last
  // (LoopOptions::alignment_cache_keyframes).
  std::deque<std::pair<int, std::shared_ptr<const loop::KeyframeAlignmentData>>> alignment_cache_;
};

}  // namespace rsslam::system
