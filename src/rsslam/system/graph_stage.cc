#include "rsslam/system/graph_stage.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "rsslam/util/error.h"
#include "rsslam/util/timer.h"

namespace rsslam::system {
namespace {

// χ² with 7 degrees of freedom (a Sim(3) edge's whitened error), 99 % quantile: an edge beyond
// it disagrees with the graph's poses by more than its own uncertainty explains.
constexpr double kChi2Quantile99Dof7 = 18.475;

}  // namespace

GraphStage::GraphStage(const SystemOptions& options, KeyframeStore* store, SystemStats* stats)
    : options_(options), store_(store), stats_(stats) {}

void GraphStage::StartMap(int id) { newest_in_graph_ = std::max(newest_in_graph_, id); }

void GraphStage::Reset() {
  edges_.clear();
  newest_in_graph_ = -1;
  held_edges_.clear();
  finished_since_optimisation_ = 0;
  loop_closed_since_optimisation_ = false;
  alignment_cache_.clear();  // keyframe ids start again from 0
}

void GraphStage::Process(const GraphJob& job, bool more_waiting) {
  KeyframeSlot* made = store_->Slot(job.new_id);
  made->odometry_edge = static_cast<int>(edges_.size());
  edges_.push_back(job.odometry);
  ++stats_->graph_edges;
  ApplyWindowEdges(job.window_edges);
  newest_in_graph_ = std::max(newest_in_graph_, job.new_id);
  FinishKeyframe(*store_->Slot(job.finished_id), job.finished_reference, !more_waiting);
  store_->CompactOutside(job.new_id, options_.map.full_keyframes, options_.map.compact_in_memory);
}

void GraphStage::ApplyWindowEdges(const std::vector<optim::PoseGraphEdge>& window_edges) {
  // The window's keyframes follow their parents, so each pair has its odometry edge.
  for (const optim::PoseGraphEdge& e : window_edges) {
    KeyframeSlot& to = *store_->Slot(e.to);
    RSSLAM_CHECK(to.parent == e.from && to.odometry_edge >= 0);
    edges_[to.odometry_edge] = e;
    to.window_edge = true;
  }
}

void GraphStage::Finish(int last_id, std::shared_ptr<const TrackingReference> last_reference) {
  if (last_id >= 0) FinishKeyframe(*store_->Slot(last_id), std::move(last_reference));
  Optimise(true);
}

int GraphStage::FirstActive() const {
  const int active = options_.loop.active_keyframes;
  return active <= 0 ? std::numeric_limits<int>::min() : newest_in_graph_ - active + 1;
}

bool GraphStage::HeldPartDisagrees(const std::map<int, Sim3>& poses) const {
  for (const int index : held_edges_) {
    const optim::PoseGraphEdge& e = edges_[index];
    const double error = optim::WhitenedErrorNorm(e, poses.at(e.from), poses.at(e.to));
    if (error * error > kChi2Quantile99Dof7) return true;
  }
  return false;
}

bool GraphStage::Solve(int first_movable, int gauge, std::map<int, Sim3>* poses,
                       int max_iterations) const {
  std::set<int> movable;
  for (const auto& [id, S] : *poses) {
    if (id != gauge && id >= first_movable) movable.insert(id);
  }
  optim::PoseGraphOptions options = options_.loop.pose_graph;
  if (max_iterations > 0) options.max_iterations = std::min(options.max_iterations, max_iterations);
  return optim::OptimisePoseGraphPart(edges_, movable, options, poses).usable;
}

void GraphStage::Optimise(bool whole) {
  if (edges_.empty()) return;
  Stopwatch watch;
  // The keyframes the graph knows; the threaded mapping stage may add newer ones meanwhile.
  std::map<int, Sim3> poses;
  const int gauge = store_->Locked([&](const auto& slots) {
    for (const auto& slot : slots) {
      if (slot->id <= newest_in_graph_) poses[slot->id] = slot->kf.S_w_kf;
    }
    return slots.front()->id;
  });
  bool usable = false;
  // A solve of the newest is of the whole while the map is no larger than the active part
  // (always with active_keyframes 0: FirstActive is then the lowest id).
  whole = whole || FirstActive() <= gauge + 1;
  int whole_iterations = 0;  // the options' own
  if (!whole) {
    usable = Solve(FirstActive(), gauge, &poses);
    whole = !usable || HeldPartDisagrees(poses);
    whole_iterations = options_.loop.triggered_whole_iterations;
  }
  if (whole) usable = Solve(gauge, gauge, &poses, whole_iterations);
  if (usable) {
    store_->Locked([&](const auto& slots) {
      std::vector<Sim3> before;  // poses before this update, by id (slots come in id order)
      before.reserve(slots.size());
      for (const auto& slot : slots) {
        before.push_back(slot->kf.S_w_kf);
        if (slot->id <= newest_in_graph_) {
          slot->kf.S_w_kf = poses[slot->id];
        } else if (slot->parent >= 0) {
          // Made during the solve: keeps its pose relative to its parent.
          slot->kf.S_w_kf =
              slots[slot->parent]->kf.S_w_kf * (before[slot->parent].Inverse() * slot->kf.S_w_kf);
        }
      }
      return 0;
    });
  }
  ++stats_->graph_optimisations;
  if (whole) ++stats_->graph_whole_solves;
  finished_since_optimisation_ = 0;
  loop_closed_since_optimisation_ = false;
  held_edges_.clear();
  stats_->times.graph_s += watch.ElapsedSeconds();
}

void GraphStage::AddConstraint(KeyframeSlot& a, KeyframeSlot& b,
                               const loop::KeyframeAlignmentData& db, bool to_parent,
                               bool* loop_closed) {
  const loop::ConstraintOptions& co = options_.loop.constraints;
  const std::shared_ptr<const loop::KeyframeAlignmentData> da = AlignmentData(a);
  const Sim3 guess = store_->PoseOf(a.id).Inverse() * store_->PoseOf(b.id);  // the graph's
  // Far apart in the graph: its relative scale may have drifted beyond the alignment's basin.
  const bool far = std::abs(a.id - b.id) > options_.loop.min_loop_id_gap;
  const loop::Sim3Constraint c = loop::ComputeConstraint(a.id, *da, b.id, db, guess, co, far);
  if (!c.accepted) {
    ++stats_->rejected_constraints;
    return;
  }
  ++stats_->sim3_constraints;
  int index = static_cast<int>(edges_.size());
  if (to_parent && b.odometry_edge >= 0 && !options_.loop.keep_odometry_edge) {
    index = b.odometry_edge;
    edges_[index] = c.edge;  // replaces the odometry edge parent → b
  } else {
    edges_.push_back(c.edge);
    ++stats_->graph_edges;
  }
  if (std::min(a.id, b.id) < FirstActive()) held_edges_.push_back(index);
  if (far) {
    ++stats_->loop_constraints;
    *loop_closed = true;
  }
}

std::shared_ptr<const loop::KeyframeAlignmentData> GraphStage::AlignmentData(
    const KeyframeSlot& slot, std::shared_ptr<const TrackingReference> reference) {
  for (auto it = alignment_cache_.begin(); it != alignment_cache_.end(); ++it) {
    if (it->first != slot.id) continue;
    auto data = it->second;
    alignment_cache_.erase(it);
    alignment_cache_.emplace_back(slot.id, data);
    return data;
  }
  auto data = std::make_shared<const loop::KeyframeAlignmentData>(loop::BuildAlignmentData(
      *slot.Full(), options_.camera, options_.tracking.reference,
      options_.loop.constraints.tracker.schedule.finest_level, std::move(reference)));
  const int capacity = options_.loop.alignment_cache_keyframes;
  if (capacity > 0) {
    if (static_cast<int>(alignment_cache_.size()) >= capacity) alignment_cache_.pop_front();
    alignment_cache_.emplace_back(slot.id, data);
  }
  return data;
}

void GraphStage::FinishKeyframe(KeyframeSlot& slot,
                                std::shared_ptr<const TrackingReference> reference, bool solve) {
  if (!options_.loop.enabled || slot.finished) return;
  slot.finished = true;
  Stopwatch watch;
  bool loop_closed = false;
  const std::shared_ptr<const loop::KeyframeAlignmentData> data =
      AlignmentData(slot, std::move(reference));
  // The window back end's edge of the pair holds the keyframes' relative pose (it saw more
  // frames than a pairwise alignment).
  if (slot.parent >= 0 && !slot.window_edge) {
    AddConstraint(*store_->Slot(slot.parent), slot, *data, true, &loop_closed);
  }
  // Candidates among the other finished keyframes, by the graph's current poses.
  std::vector<loop::KeyframePose> poses;
  const Sim3 S_w_slot = store_->Locked([&](const auto& slots) {
    for (const auto& k : slots) {
      if (k->finished && k->id != slot.id && k->id != slot.parent) {
        poses.push_back({k->id, k->kf.S_w_kf});
      }
    }
    return slot.kf.S_w_kf;
  });
  const std::vector<int> candidates =
      loop::SelectCandidates(poses, {slot.id, S_w_slot}, options_.loop.constraints.candidates,
                             options_.loop.min_loop_id_gap);
  for (const int id : candidates)
    AddConstraint(*store_->Slot(id), slot, *data, false, &loop_closed);
  stats_->times.constraints_s += watch.ElapsedSeconds();
  ++finished_since_optimisation_;
  loop_closed_since_optimisation_ = loop_closed_since_optimisation_ || loop_closed;
  if (solve && (loop_closed_since_optimisation_ ||
                finished_since_optimisation_ >= options_.loop.optimise_every_keyframes)) {
    Optimise(false);
  }
}

}  // namespace rsslam::system
