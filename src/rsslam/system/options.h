// The Options tree of the whole system: every tunable with its default, each declared once in
// its struct's Visit (util/option_spec.h). apps/ fills it from flags and config files and writes
// it into summary.json; measurements behind the defaults are in docs/experiments.md.
#pragma once

#include <cstdint>
#include <string>

#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/depth/options.h"
#include "rsslam/loop/constraints.h"
#include "rsslam/optim/pose_graph.h"
#include "rsslam/rs/depth_grid.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/tracking/rs_se3_tracker.h"
#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/tracking_recovery.h"
#include "rsslam/tracking/tracking_reference.h"
#include "rsslam/util/option_spec.h"
#include "rsslam/window/options.h"

namespace rsslam::system {

enum class RollingShutterMode {
  kOff,              // treat every frame as global shutter (plain LSD-SLAM)
  kRectifyRotation,  // rectify rows with the rotation-only model (eq. 3.2), then track
  kRectify,          // rectify rows with rotation + plane-induced translation (eq. 3.5)
  // Track the raw frame with the rolling-shutter-aware tracker (first-row pose and velocity),
  // then rectify it with that motion for new keyframes; the depth update searches the raw rows.
  kAware,
};
EnumNames<RollingShutterMode> RollingShutterModeNames();
const char* ToString(RollingShutterMode mode);
RollingShutterMode ParseRollingShutterMode(const std::string& s);  // InputError if unknown

// Where the rectify modes take a frame's intra-frame motion from.
enum class RsMotionSource {
  kKeyframe,  // the thesis: interpolate from identity at the keyframe to the prediction at t_f
  kVelocity,  // the motion from a recent tracked frame to the prediction at t_f
};
EnumNames<RsMotionSource> RsMotionSourceNames();

// Rectify modes (thesis §3.1): each row moved to the first-row pose before tracking.
struct RectifyOptions {
  RsMotionSource motion = RsMotionSource::kVelocity;
  // Track, rectify again with the tracked pose, track again this many more times (0: the
  // thesis' single pass with the prediction).
  int extra_iterations = 1;
  template <class V>
  void Visit(V& v) {
    v.Enum(motion, Opt("motion", "Intra-frame motion: velocity | keyframe (the thesis)"),
           RsMotionSourceNames());
    v(extra_iterations, Opt("extra_iterations", "Rectify-and-track passes after the first")
                            .Range(0, 10));
  }
};

// Aware mode: the tracker's velocity priors as the system sets them (a stiff prior tying the
// velocity to the motion since a recent frame, none towards the prediction).
struct AwareOptions {
  RsSE3TrackerParams tracker = SystemTrackerParams();
  // The motion prior's anchor: the oldest tracked frame at most this long before (0: the last).
  double motion_window_s = 0.11;
  // The keyframe depth moved into a tracked frame for its rectification (rs/depth_grid.h).
  rs::DepthGridOptions depth_grid;
  template <class V>
  void Visit(V& v) {
    v.Group(tracker, "tracker");
    v(motion_window_s, Opt("motion_window_s", "Motion prior's anchor window").Unit("s").Min(0));
    v.Group(depth_grid, "depth_grid");
  }

 private:
  static RsSE3TrackerParams SystemTrackerParams() {
    RsSE3TrackerParams p;
    p.velocity_prior_weight_v = p.velocity_prior_weight_w = 0.0;
    p.motion_prior_weight_v = p.motion_prior_weight_w = 1e6;
    return p;
  }
};

struct RollingShutterOptions {
  RollingShutterMode mode = RollingShutterMode::kOff;
  // The velocity of recent frames predicts a frame's intra-frame motion: from the oldest tracked
  // frame at most this long before (a one-frame velocity of rectified frames feeds back on
  // itself), and a longer window while the random initial depth converges.
  double velocity_window_s = 0.11;
  double bootstrap_velocity_window_s = 0.134;
  // The row-wise warp (plane 1 = the keyframe's mean depth, keyframe units).
  rs::RectifierOptions rectifier;
  RectifyOptions rectify;
  AwareOptions aware;
  void Check() const;  // InputError
  template <class V>
  void Visit(V& v) {
    v.Enum(mode,
           Opt("mode", "off | rectify-rotation | rectify (rows moved with the predicted motion, "
                       "then tracked) | aware (pose and velocity tracked with the row in the "
                       "residual)")
               .Flag("--rolling-shutter"),
           RollingShutterModeNames());
    v(velocity_window_s, Opt("velocity_window_s", "Velocity of recent frames over").Unit("s").Above(0));
    v(bootstrap_velocity_window_s,
      Opt("bootstrap_velocity_window_s", "... during the bootstrap").Unit("s").Above(0));
    v.Group(rectifier, "rectifier");
    v.Group(rectify, "rectify");
    v.Group(aware, "aware");
  }
};

// Tracking a frame against the current keyframe, and when it counts as lost.
struct TrackingOptions {
  TrackingReference::Options reference;
  SE3Tracker::Options tracker;
  RecoveryOptions recovery;
  // Real cameras converge to mean costs of 3–6 where synthetic frames sit near 1: a frame is
  // lost above the tracker's limit or this factor × the median cost of recent good frames.
  double max_cost_over_median = 2.0;
  int cost_history_frames = 15;
  // Keyframes tried per lost frame: the nearest to the last pose, then as many of a sweep over
  // the map at their own poses (tracking_stage.h).
  int relocalisation_candidates = 5;
  // A frame with fewer pixels of usable gradient (lens cap, blur, a white wall) is lost
  // ("no texture") without tracking.
  double min_textured_fraction = 0.002;
  void Check() const;  // InputError
  template <class V>
  void Visit(V& v) {
    v.Group(reference, "reference");
    v.Group(tracker, "tracker");
    v.Group(recovery, "recovery");
    v(max_cost_over_median, Opt("max_cost_over_median", "Lost above this x median cost").Min(1));
    v(cost_history_frames, Opt("cost_history_frames", "Frames of that median").Min(1));
    v(relocalisation_candidates,
      Opt("relocalisation_candidates",
          "Keyframes tried per lost frame: the nearest, then as many of a sweep over the map")
          .Min(1));
    v(min_textured_fraction,
      Opt("min_textured_fraction", "Lost below this textured fraction").Min(0).Below(1));
  }
};

// How System runs its stages (system.h). Both runners use the same algorithms and options.
enum class RunnerMode {
  kSynchronous,  // every stage in the caller's thread, in order: bit-reproducible for a seed
  kThreaded,     // tracking in the caller's thread, mapping and graph optimisation in two more
};
EnumNames<RunnerMode> RunnerModeNames();
const char* ToString(RunnerMode mode);
RunnerMode ParseRunnerMode(const std::string& s);  // "sync" | "threaded"; InputError otherwise

struct RunnerOptions {
  RunnerMode mode = RunnerMode::kSynchronous;
  // Threaded: tracked frames waiting for mapping; when full, the oldest depth update makes room
  // (a new-keyframe request waits). Two absorb one slow update (a keyframe's propagation).
  int mapping_queue_frames = 2;
  // Threaded: tracking waits while more frames than this are not mapped (1 overlaps tracking of
  // one frame with mapping of the last; 0: lockstep; −1: never waits).
  int max_mapping_lag_frames = 1;
  // Threaded: threads of the depth update inside the mapping thread (tracking and mapping keep
  // both cores busy already).
  int mapping_depth_threads = 1;
  // Threaded: the optimisation thread's nice value is raised by this much (Linux): its bursts
  // after each keyframe may wait, tracking and mapping may not.
  int graph_thread_nice = 0;
  template <class V>
  void Visit(V& v) {
    v.Enum(mode,
           Opt("mode", "sync (one thread, bit-reproducible) | threaded (tracking, mapping and "
                       "graph optimisation in three threads)")
               .Flag("--runner"),
           RunnerModeNames());
    v(mapping_queue_frames, Opt("mapping_queue_frames", "Mapping queue length").Min(1));
    v(max_mapping_lag_frames, Opt("max_mapping_lag_frames", "Frames tracking runs ahead").Min(-1));
    v(mapping_depth_threads, Opt("mapping_depth_threads", "Depth-update threads").Range(1, 64));
    v(graph_thread_nice, Opt("graph_thread_nice", "Nice of the graph thread").Range(0, 19));
  }
};

// Sim(3) constraints between keyframes and loop closure (DESIGN.md §5 "Keyframes and graph"):
// a finished keyframe is aligned with its parent and nearby keyframes (loop/constraints.h), and
// the pose graph is optimised.
struct LoopOptions {
  // false: odometry edges only, optimised once at the end (LSD-SLAM without constraint search).
  bool enabled = true;
  // Keep the odometry edge beside the Sim(3) alignment with the parent (else it is replaced).
  bool keep_odometry_edge = false;
  int optimise_every_keyframes = 1;  // and whenever a loop constraint is added
  int min_loop_id_gap = 10;          // ids further apart close a loop
  // The solve after a keyframe moves the newest this many keyframes and holds the rest, so its
  // cost does not grow with the map; the whole graph is solved when a constraint into the held
  // part still disagrees with the solved poses (χ², 99 %), and at the end (0: always whole).
  int active_keyframes = 50;
  // Iterations of a whole solve that follows the newest keyframes' solve (a constraint into the
  // held part disagrees, or that solve failed): it starts at their solution and its first steps
  // spread the correction; the run's last solve converges (pose_graph.max_iterations).
  int triggered_whole_iterations = 5;
  // Finished keyframes whose alignment data (~8 MB at 640 × 480) is kept for constraints.
  int alignment_cache_keyframes = 8;
  loop::ConstraintOptions constraints;
  optim::PoseGraphOptions pose_graph;
  void Check() const;  // InputError
  template <class V>
  void Visit(V& v) {
    v(enabled, Opt("enabled", "Sim(3) constraints between keyframes and loop closure "
                              "(--no-loop-closure: odometry edges only, one solve at the end)")
                   .Flag("--loop-closure"));
    v(keep_odometry_edge, Opt("keep_odometry_edge", "Keep odometry edges beside alignments"));
    v(optimise_every_keyframes, Opt("optimise_every_keyframes", "Solve every so many").Min(1));
    v(min_loop_id_gap, Opt("min_loop_id_gap", "Id gap of a loop").Min(1));
    v(active_keyframes,
      Opt("active_keyframes", "Newest keyframes a solve moves (0: the whole graph)").Min(0));
    v(triggered_whole_iterations,
      Opt("triggered_whole_iterations", "Iterations of a whole solve a held constraint triggers")
          .Min(1));
    v(alignment_cache_keyframes, Opt("alignment_cache_keyframes", "Alignment data kept").Min(0));
    v.Group(constraints, "constraints");
    v.Group(pose_graph, "pose_graph");
  }
};

// The first frames: the random initial depth converges (LSD-SLAM's bootstrap), and the two-pass
// bootstrap (system/bootstrap_replay.h) restarts from a probe's converged depth.
struct BootstrapOptions {
  // Frames after (re)initialisation during which low tracking quality is not loss.
  int frames = 20;
  // The first keyframe may be replaced during the bootstrap once this many frames refined it
  // and fewer than max_usage of its points are in view (fast motion leaves its view early).
  int keyframe_updates = 8;
  float keyframe_max_usage = 0.5f;
  // The probe: at most this many frames (0: no replay, LSD-SLAM's start), stopping at a
  // keyframe after max_keyframes; the newest probe keyframe whose depth carried into the first
  // frame covers min_coverage of its estimates is used.
  int replay_frames = 60;
  int replay_max_keyframes = 4;
  float replay_min_coverage = 0.6f;
  template <class V>
  void Visit(V& v) {
    v(frames, Opt("frames", "Frames before low quality counts as loss").Min(0));
    v(keyframe_updates, Opt("keyframe_updates", "Refinements before an early keyframe").Min(0));
    v(keyframe_max_usage, Opt("keyframe_max_usage", "... once usage is below").Range(0, 1));
    v(replay_frames,
      Opt("replay_frames", "Two-pass bootstrap: probe frames (0: start from the random depth)")
          .Min(0)
          .Flag("--bootstrap-replay"));
    v(replay_max_keyframes, Opt("replay_max_keyframes", "Probe keyframes at most").Min(1));
    v(replay_min_coverage, Opt("replay_min_coverage", "Carried depth coverage").Range(0, 1));
  }
};

// The memory of long runs: a keyframe outside the active map, replaced as the current one and
// more than `full_keyframes` keyframes older than the newest, is kept compact
// (map/compact_keyframe.h, lossless) and restored for a relocalisation or a loop constraint;
// beyond the newest `compact_in_memory` compact ones, they wait in a file on disk
// (SystemOptions::keyframe_cache_dir), so that memory stays bounded however long the run.
struct MapOptions {
  int full_keyframes = 12;     // −1: every keyframe kept in full
  int compact_in_memory = 40;  // −1: every compact keyframe kept in memory
  void Check() const;          // InputError
  template <class V>
  void Visit(V& v) {
    v(full_keyframes,
      Opt("full_keyframes", "Newest keyframes kept in full, older ones compact (-1: all full)")
          .Min(-1));
    v(compact_in_memory,
      Opt("compact_in_memory",
          "Compact keyframes kept in memory, the newest; older ones wait on disk (-1: all)")
          .Min(-1));
  }
};

// What refines the keyframes behind tracking (DESIGN.md §5).
enum class Backend {
  kFilter,  // LSD-SLAM: per-pixel depth filters, keyframes aligned pairwise in Sim(3)
  // The filters as candidates, and a window of the newest keyframes, their poses and points'
  // depths optimised jointly on the photometric error (window/window.h); the pose graph takes
  // the window's relative poses of consecutive keyframes.
  kWindow,
};
EnumNames<Backend> BackendNames();

struct SystemOptions {
  PinholeCamera camera;         // of the (undistorted) input images, from the calibration
  RollingShutterTiming timing;  // from the calibration (t_r = 0: global shutter)
  uint64_t seed = 0;            // random initial depth of the first keyframe (LSD-SLAM)
  TrackingOptions tracking;
  depth::DepthOptions depth;
  depth::KeyframeSelectionOptions keyframes;
  RollingShutterOptions rolling_shutter;
  LoopOptions loop;
  RunnerOptions runner;
  BootstrapOptions bootstrap;
  MapOptions map;
  // Where the keyframes spilled to disk go (an anonymous file, gone when the run ends): the run's
  // output folder; empty: the temporary folder. Not a tunable: the application sets it.
  std::string keyframe_cache_dir;
  Backend backend = Backend::kFilter;
  window::WindowOptions window;
  void Check() const;  // throws InputError
  // `keyframes` as the run uses it: a threshold of 0 becomes the back end's, LSD-SLAM's 1 for
  // the filter and 0.25 for the window, whose points need the short baselines and overlaps of
  // DSO's dense keyframes (docs/window.md, "Denser keyframes").
  depth::KeyframeSelectionOptions KeyframeSelection() const;
  // The tunables (camera and timing come from the calibration).
  template <class V>
  void Visit(V& v) {
    v(seed, Opt("seed", "Seed of the random initial depth").Flag("--seed"));
    v.Group(tracking, "tracking");
    v.Group(depth, "depth");
    v.Group(keyframes, "keyframes");
    v.Group(rolling_shutter, "rolling_shutter");
    v.Group(loop, "loop");
    v.Group(runner, "runner");
    v.Group(bootstrap, "bootstrap");
    v.Group(map, "map");
    v.Enum(backend,
           Opt("backend", "filter (LSD-SLAM's depth filters) | window (the filters' points, "
                          "poses and depths of the newest keyframes optimised jointly)")
               .Flag("--backend"),
           BackendNames());
    v.Group(window, "window");
  }
};

}  // namespace rsslam::system
