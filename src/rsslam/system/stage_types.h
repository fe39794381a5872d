// What the stages hand each other (system.h): the tracking stage gives the mapping stage a
// MappingJob per tracked frame, the mapping stage gives the graph stage a GraphJob per new
// keyframe; and the statistics each stage keeps (each field is written by one stage only).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "rsslam/image/image.h"
#include "rsslam/map/frame.h"
#include "rsslam/optim/pose_graph.h"
#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/tracking_reference.h"

namespace rsslam::system {

struct StageTimes {
  double rectify_s = 0, track_s = 0, depth_s = 0, keyframe_s = 0, graph_s = 0;
  double constraints_s = 0;  // Sim(3) constraint search (candidates, alignments, checks)
  // Views of the current keyframe for tracking (its tracking reference from the refined depth).
  double view_s = 0;
  double snapshot_s = 0;  // threaded: the depth snapshots mapping publishes for the views
  double window_s = 0;    // the window back end's optimisations
};

struct SystemStats {
  // Tracking stage.
  int64_t frames = 0;
  int64_t tracked = 0;            // written with a pose (includes relocalised and the first frame)
  int64_t lost = 0;               // reported lost
  int64_t relocalised = 0;        // frames that recovered against a keyframe after a loss
  int64_t recovery_guesses = 0;   // frames that needed an alternative initial guess
  int64_t rejected_frames = 0;    // frames of the wrong size or time (counted, not processed)
  int64_t reinitialisations = 0;  // restarts after tracking diverged during the bootstrap
  int64_t depth_dropped_queue_full = 0;  // threaded: the mapping queue was full
  // Mapping stage.
  int64_t keyframes = 0;
  int64_t depth_updates = 0;
  int64_t depth_skipped = 0;             // frames that gave too little baseline for stereo
  int64_t depth_dropped_stale = 0;       // threaded: their keyframe was no longer refined
  int64_t window_solves = 0;             // window back end: optimisations after a new keyframe
  int64_t window_rejected = 0;           // of those, failed the check against the tracking
  int64_t window_depth_corrections = 0;  // new keyframes whose depth its points corrected
  // Graph stage.
  int64_t graph_edges = 0;
  int64_t sim3_constraints = 0;      // accepted Sim(3) constraints (parent, neighbours, loops)
  int64_t loop_constraints = 0;      // of those, between keyframes far apart in id (loops)
  int64_t rejected_constraints = 0;  // pairs whose alignment was lost or failed the check
  int64_t graph_optimisations = 0;   // pose-graph solves (incremental and final)
  int64_t graph_whole_solves = 0;    // of those, of the whole graph (else its newest keyframes)
  // rectify_s, track_s, view_s: tracking; depth_s, keyframe_s, snapshot_s, window_s: mapping;
  // the rest: graph.
  StageTimes times;
};

// A tracked frame for the mapping stage.
struct MappingJob {
  bool valid = false;
  bool new_keyframe = false;  // make it a keyframe (else refine the keyframe's depth with it)
  bool droppable = false;     // threaded: may make room for a newer frame in the mapping queue
  int64_t index = 0;
  double t_s = 0;
  int keyframe_id = -1;  // T_kf_f is relative to this keyframe
  SE3 T_kf_f;
  SE3TrackingResult tracking;
  bool rectified = false;  // the processed image is rectified (a new keyframe's flag)
  Frame frame;             // pyramid and gradients (the depth update)
  ImageF image;            // the processed image (a new keyframe)
  // Aware mode: the depth update searches the raw frame with the tracked velocity (first-row
  // camera, keyframe_id's units per second; depth/row_stereo.h) instead of `frame`.
  bool raw_rows = false;
  ImageF raw_image;
  Vec6 velocity = Vec6::Zero();
  // The frame's brightness against keyframe_id's (identity without affine estimation): the depth
  // update's SSD compares in it, and a new keyframe keeps it.
  AffineBrightness affine;
};

// A new keyframe for the graph stage: its odometry edge and the keyframe it finished.
struct GraphJob {
  optim::PoseGraphEdge odometry;
  int new_id = -1;
  int finished_id = -1;
  // The finished keyframe's tracking reference when it was built from its final depth (its
  // alignment data reuses it), else null.
  std::shared_ptr<const TrackingReference> finished_reference;
  // The window back end: the refined edges of consecutive keyframes in the window (each replaces
  // the pair's odometry edge or its earlier window edge).
  std::vector<optim::PoseGraphEdge> window_edges;
};

}  // namespace rsslam::system
