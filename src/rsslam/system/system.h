// The SLAM system facade: feed frames, get poses (DESIGN.md §2; LSD-SLAM's SlamSystem without its
// globals and with its three threads made explicit stages).
//
// Per frame: [rectify rows with the predicted motion] → track against the current keyframe
// (SE(3) direct alignment, with recovery guesses) → either refine the keyframe's depth with the
// frame (small-baseline stereo) or make the frame the new keyframe (propagate depth, normalise its
// scale, add an odometry edge to the pose graph). The keyframe it replaces is then finished: its
// Sim(3) constraints to its parent and to nearby keyframes (loop closures) are added and the pose
// graph is optimised, moving keyframe world poses only (LoopOptions). A frame whose tracking is
// lost is reported lost, never written as tracked; the following frames try to relocalise
// against nearby keyframes. In aware mode (RollingShutterMode::kAware) the raw rolling-shutter
// frame is tracked with the first-row pose and the velocity (RsSE3Tracker, the row in the
// residual) and then rectified with that motion for the depth update and new keyframes (or,
// with RollingShutterOptions::aware_keyframe raw, made a keyframe as it is, with its velocity:
// its pixels are then seen from their rows' cameras, map/keyframe_rows.h).
//
// That work is three stages (RunnerOptions chooses how they run):
//   tracking      TrackStage: prediction, rectification, tracking, the keyframe decision; it
//                 tracks against a KeyframeView (the current keyframe's tracking reference and
//                 depth, immutable once made) and hands a MappingJob on;
//   mapping       MapStage: the depth update of the current keyframe, or a new keyframe
//                 (propagation), then a new KeyframeView; hands a GraphJob on per new keyframe;
//   optimisation  GraphStage: the odometry edge, the finished keyframe's Sim(3) constraints and
//                 the pose-graph solve, which moves keyframe world poses.
// Synchronous: Feed runs the three in order in the caller's thread: bit-reproducible for a seed.
// Threaded: tracking runs in the caller's thread (Feed returns the frame's result), mapping and
// optimisation in a thread each, joined by bounded queues closed at the end of the stream
// (Finish, which joins). Tracking never waits for the depth update of the frame it just
// tracked (but in a lockstep bootstrap): it tracks against the last view the mapping thread
// published and goes on with the next frame while mapping works on this one (mapping publishes a
// view after every depth update). It waits only (a) while more than
// RunnerOptions::max_mapping_lag_frames frames are not yet mapped (default 1: tracking of a frame
// overlaps mapping of the previous one; optionally 0 during the bootstrap,
// RunnerOptions::lockstep_bootstrap), (b) after requesting a new keyframe, until it is made (a
// propagation, every few dozen frames: frames tracked on against the old keyframe lost accuracy),
// and (c) before a relocalisation or re-initialisation (rare), until mapping and optimisation are
// idle; these then run as in the synchronous runner. With no lag bound (−1) a full mapping queue
// drops its oldest depth update for the newer frame (counted in
// SystemStats::depth_dropped_queue_full); a new-keyframe request is never dropped. The
// optimisation thread runs constraints and solves behind mapping: a keyframe made during a solve
// keeps its pose relative to its parent. In lockstep (lag 0) and without loop closure it gives
// the synchronous runner's trajectory bit for bit (threaded_runner_test.cc).
//
// Ownership in the threaded runner (the synchronous one runs all of it in one thread):
//   tracking thread   the motion model, tracker, cost history, frame records, last image, the
//                     view it tracks against (view_), SystemStats' tracking fields;
//   mapping thread    the current keyframe's depth and frame (current_), keyframe creation,
//                     SystemStats' mapping fields, the snapshot buffers; publishes views
//                     (snapshots of the depth) under view_mutex_;
//   optimisation      edges_, the finished flags, SystemStats' graph fields;
//   graph_mutex_      the keyframes_ vector itself and every keyframe's world pose S_w_kf
//                     (written by mapping when a keyframe is made and by the solve);
//   immutable         a finished keyframe's depth and image (read by the optimisation thread
//                     and relocalisation), a published KeyframeView.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "rsslam/geometry/trajectory.h"
#include "rsslam/image/image.h"
#include "rsslam/io/ply.h"
#include "rsslam/loop/constraints.h"
#include "rsslam/map/keyframe.h"
#include "rsslam/optim/pose_graph.h"
#include "rsslam/rs/motion.h"
#include "rsslam/system/observer.h"
#include "rsslam/system/options.h"
#include "rsslam/system/oracle.h"
#include "rsslam/tracking/rs_se3_tracker.h"
#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/tracking_reference.h"
#include "rsslam/util/bounded_queue.h"

namespace rsslam::system {

struct StageTimes {
  double rectify_s = 0, track_s = 0, depth_s = 0, keyframe_s = 0, graph_s = 0;
  double constraints_s = 0;  // Sim(3) constraint search (candidates, alignments, checks)
  // Views of the current keyframe for tracking (KeyframeView: its tracking reference built from
  // the refined depth); not in depth_s or track_s (but for the one a relocalisation publishes).
  double view_s = 0;
  // Threaded: the depth snapshots the mapping thread publishes for the views (copies).
  double snapshot_s = 0;
};

// Each field is written by one stage only (the threaded runner reads them after Finish()).
struct SystemStats {
  // Tracking stage.
  int64_t frames = 0;
  int64_t tracked = 0;            // written with a pose (includes relocalised and the first frame)
  int64_t lost = 0;               // reported lost
  int64_t relocalised = 0;        // frames that recovered against a keyframe after a loss
  int64_t recovery_guesses = 0;   // frames that needed an alternative initial guess
  int64_t rejected_frames = 0;    // frames of the wrong size (counted, not processed)
  int64_t reinitialisations = 0;  // restarts after tracking diverged during the bootstrap
  // Threaded: depth updates dropped because the mapping queue was full.
  int64_t depth_dropped_queue_full = 0;
  // Mapping stage.
  int64_t keyframes = 0;
  int64_t depth_updates = 0;
  int64_t depth_skipped = 0;  // frames that gave too little baseline for stereo
  // Tracking stage: depth updates rectified again with the next frame's pose
  // (RollingShutterOptions::delayed_depth_rectification).
  int64_t depth_rerectified = 0;
  // Threaded: depth updates dropped because their keyframe was no longer refined (finished, or
  // two keyframes behind).
  int64_t depth_dropped_stale = 0;
  // Optimisation stage.
  int64_t graph_edges = 0;
  int64_t sim3_constraints = 0;      // accepted Sim(3) constraints (parent, neighbours, loops)
  int64_t loop_constraints = 0;      // of those, between keyframes far apart in id (loops)
  int64_t rejected_constraints = 0;  // pairs whose alignment was lost or failed the check
  int64_t graph_optimisations = 0;   // pose-graph solves (incremental and final)
  // rectify_s, track_s, view_s: tracking; depth_s, keyframe_s, snapshot_s: mapping; the rest:
  // graph.
  StageTimes times;
};

class System {
 public:
  // options.Check() is called; the threaded runner starts its two threads here.
  explicit System(const SystemOptions& options);
  ~System();  // joins the threads if Finish() was not called (results then incomplete)
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  // Observers are not owned and must outlive the system; add them before the first frame.
  // OnFrame comes from the caller's thread; OnKeyframe from the mapping stage's thread.
  void AddObserver(Observer* observer);

  // Processes one frame: `image` is grey, undistorted, of the options' camera size (another size
  // is rejected: counted and reported lost). `t_s` is the first-row time; times must increase.
  // Threaded: `new_keyframe` in the result means a new keyframe was requested from this frame.
  FrameResult Feed(int64_t index, double t_s, const ImageF& image);

  // End of stream: the threaded runner drains its queues and joins its threads; then the last
  // keyframe's constraints and the final pose-graph optimisation. Call once after the last
  // frame; the accessors below are meant for after it (or for the synchronous runner).
  void Finish();

  const SystemStats& stats() const { return stats_; }
  const SystemOptions& options() const { return options_; }

  // Keyframe poses (camera-to-world; the Sim(3) scale dropped) at their times.
  Trajectory KeyframeTrajectory() const;
  // Every written frame's pose, re-expressed through its keyframe's current pose: after the
  // final pose-graph optimisation this is the corrected trajectory (the poses streamed while
  // running used the keyframe poses of that moment).
  Trajectory FrameTrajectory() const;
  // Semi-dense points of every keyframe in world coordinates, with their grey value; estimates
  // with a variance above `max_idepth_var` or validity below `min_validity` are left out.
  std::vector<PlyPoint> PointCloud(float max_idepth_var = 0.01f, int min_validity = 10) const;

  // Experiments and tests: rectify with a known camera motion T_w_c(t) (e.g. the simulator's
  // ground truth, metres) instead of the predicted one; `plane_depth` is the translation model's
  // plane depth in the same units. An empty function goes back to the prediction.
  // `every_row`: each row's pose from T_w_c_at itself, not the straight line between the poses
  // at the first and the last row.
  void SetKnownMotion(std::function<SE3(double)> T_w_c_at, double plane_depth,
                      bool every_row = false);
  // Experiments, with SetKnownMotion: the translation model's depth from the scene itself.
  // `z_depth_at(t_s)` gives the z-depth of every pixel in the camera at first-row time t_s (the
  // simulator's global-shutter depth), in the known motion's units; 0 where unknown (the plane
  // there). Empty: back to the plane or the keyframe's depth.
  void SetKnownDepth(std::function<ImageF(double)> z_depth_at);

  // Experiments (oracle.h): ground truth in one place of the loop at a time. Synchronous runner
  // only (the oracle's cached true depth is not shared between threads). Call before the first
  // frame.
  void SetOracle(OracleInputs oracle);
  const std::vector<OracleDepthRecord>& oracle_depth_records() const {
    return oracle_depth_records_;
  }

  // Bootstrap replay (bootstrap_replay.h): the depth of the newest keyframe that still sees the
  // first keyframe's view, carried into the first keyframe's image through their relative Sim(3)
  // pose (propagation, hole filling, regularisation, as a new keyframe). The newest keyframe whose
  // carried estimates number at least `min_coverage` times the first keyframe's own is used; the
  // first keyframe's own depth when none does. Nullopt before the first frame or after a
  // re-initialisation (the first keyframe is then no longer where the run starts). It reads the
  // current keyframe's depth: call it with the synchronous runner or after Finish().
  struct CarriedDepth {
    DepthMap depth;
    int from_keyframe = 0;  // id of the keyframe it comes from
    double coverage = 1;    // its estimates over the first keyframe's own
  };
  std::optional<CarriedDepth> DepthInFirstKeyframe(double min_coverage) const;
  // Before the first frame: the first keyframe starts from `depth` (of the camera's size;
  // InputError otherwise) instead of the random initial depth, and the bootstrap's allowances
  // (bootstrap_frames) are skipped: the depth has converged already. A re-initialisation later
  // starts from random depth as usual.
  void SetInitialDepth(DepthMap depth);

  // The image that tracking and depth used for the last frame (rectified in RS modes).
  const ImageF& last_processed_image() const { return last_image_; }
  // RollingShutterOptions::delayed_depth_rectification: the image the last rectified-again depth
  // update used (the frame before the last; empty before the first).
  const ImageF& last_rerectified_image() const { return last_rerectified_; }
  int num_keyframes() const;

 private:
  struct KeyframeSlot;
  struct KeyframeView;
  struct MappingJob;
  struct GraphJob;

  bool threaded() const { return options_.runner.mode == RunnerMode::kThreaded; }

  // --- Tracking stage (caller's thread) ---
  // Hands a job to the mapping stage (synchronous: runs it; threaded: queues it). `r`: the
  // frame's result (its keyframe id once a requested keyframe is made), or null.
  void DispatchJob(MappingJob job, FrameResult* r);
  // RollingShutterOptions::delayed_depth_rectification: rectifies the held job's raw image again
  // with the motion from its tracked pose to the next frame's (world pose T_w_next at t_next_s)
  // and rebuilds its frame; leaves it as it is when the next frame was not tracked against the
  // same keyframe.
  void RerectifyHeldJob(MappingJob* job, const FrameResult& next);
  // RollingShutterOptions::aware_next_velocity: the held job's velocity from its tracked pose to
  // the next frame's (the motion model's last pose, in the same keyframe), and its new keyframe
  // image (or rectified depth-update frame) rectified with it.
  void ApplyNextFrameVelocity(const ImageF& raw, const FrameResult& next, MappingJob* job);
  // Fills `job` (job->valid) with the mapping work the frame gives.
  FrameResult TrackStage(int64_t index, double t_s, const ImageF& image, MappingJob* job);
  // `rectified`: the image is rectified (known motion), so later rectified frames match it.
  // `valid`: the rectifier's mask (empty: every pixel is scene; rs/invalid_region.h).
  FrameResult Initialise(int64_t index, double t_s, const ImageF& image, bool rectified = false,
                         const std::vector<uint8_t>& valid = {});
  // The view to track against now; moves the motion model into a newly made keyframe.
  void SyncView();
  SE3 PredictPose(double t_s) const;
  // Both write RectifyImage's mask into `valid` (1 where the source lies inside the RS image).
  // `window_s`: the velocity source's window (RollingShutterOptions; <= 0: velocity_window_s).
  ImageF Rectify(const ImageF& raw, double t_s, const SE3& T_kf_f, std::vector<uint8_t>* valid,
                 double window_s = 0) const;
  // Rectify's warp with a given motion (T_kf_c at each row time; keyframe units).
  ImageF RectifyWithMotion(const ImageF& raw, double t_s, const SE3& T_kf_f,
                           const rs::IntraFrameMotion& motion, std::vector<uint8_t>* valid) const;
  // SetKnownMotion's; `T_kf_f` (null before a map exists): the pose the keyframe's depth is
  // moved into the frame with (RollingShutterOptions::translation_depth).
  ImageF RectifyWithKnownMotion(const ImageF& raw, double t_s, std::vector<uint8_t>* valid,
                                const SE3* T_kf_f = nullptr) const;
  // The current keyframe's inverse depth at the rectifier's grid nodes of a frame at T_kf_f,
  // times `idepth_scale`; empty with the plane model or too little depth (rs/depth_grid.h).
  rs::InverseDepthGrid KeyframeDepthGrid(const SE3& T_kf_f, double idepth_scale,
                                         RsTranslationDepth depth) const;
  // SetOracle's: the raw frame rectified with the true motion (every row's pose; the true depth
  // when the oracle has it).
  ImageF RectifyWithTrueMotion(const ImageF& raw, double t_s, std::vector<uint8_t>* valid) const;
  // SetOracle's true z-depth of a keyframe (cached for the newest keyframe asked for).
  // `raw`: a raw keyframe's (OracleInputs::raw_z_at).
  const ImageF& OracleZ(int keyframe_id, double keyframe_t_s, bool raw = false) const;
  // SetOracle's keyframe_depth: the slot's estimates replaced by the true depth in its scale.
  void ApplyOracleDepth(KeyframeSlot* slot);
  // A lost frame rectified for relocalisation (RollingShutterOptions::rectify_relocalisation).
  ImageF RectifyForRelocalisation(const ImageF& raw, double t_s) const;
  // Aware mode: rectifies with the tracked first-row pose and velocity (keyframe units).
  ImageF RectifyWithVelocity(const ImageF& raw, double t_s, const SE3& T_kf_f, const Vec6& velocity,
                             std::vector<uint8_t>* valid) const;
  // The velocity source's anchor: the oldest remembered pose at most window_s before t_s (else
  // the newest before it); null when there is none.
  const StampedPose* VelocityAnchor(double t_s, double window_s) const;
  // Aware mode: the constant-velocity prediction (v, ω) in the predicted first-row camera,
  // keyframe units, from the velocity anchor to the predicted pose.
  Vec6 PredictVelocity(double t_s, const SE3& T_kf_pred) const;
  // Aware mode: tracks the raw frame with the aware tracker from the prediction; when that is
  // lost, finds a pose with the global-shutter recovery guesses and tracks aware from it.
  // `velocity` holds the prediction and gets the estimate.
  SE3TrackingResult TrackAware(const TrackingReference& reference, const TrackingFrame& raw,
                               const SE3& T_kf_pred, const RsMotionAnchor& anchor, Vec6* velocity);
  // Aware mode: the motion prior's anchor for a frame at t_s (RollingShutterOptions::
  // aware_motion_window_s), in the current keyframe's coordinates; none without a tracked pose.
  RsMotionAnchor MotionAnchor(double t_s) const;
  void RememberPose(double t_s, const SE3& T_w_c);
  bool TryRelocalise(int64_t index, double t_s, const ImageF& image, FrameResult* result);
  void AcceptPose(double t_s, const SE3& T_kf_f);
  // The tracker's cost limit for the next frame (LossOptions), from recent_costs_.
  double CostLimit() const;
  // Relocalisation's brightness guess for a frame like the last tracked one against `slot`.
  AffineBrightness BrightnessGuess(const KeyframeSlot& slot) const;
  void RememberCost(double final_cost);
  void Notify(const FrameResult& r);
  // Remembers a written frame relative to its keyframe (for FrameTrajectory).
  void RecordFrame(const FrameResult& r);
  // Threaded: waits until the mapping and optimisation threads have nothing left to do (they
  // then wait on their empty queues and touch nothing until the next job).
  void WaitIdle();
  void JobDone(bool mapping);  // a worker finished (or dropped) a job (WaitIdle)
  // Threaded: waits until the mapping thread published the keyframe requested from `from_id`;
  // returns its id.
  int WaitForKeyframe(int from_id);  // a worker finished a job (WaitIdle)

  // --- Mapping stage ---
  // Returns the id of the keyframe the frame is now expressed in (a new one if made).
  int MapStage(MappingJob& job);
  // A raw keyframe's velocity from its first frame after it (tracked at T_kf_f, first row at
  // t_s; RollingShutterOptions::raw_keyframe_velocity_max_dt_s).
  void RefineKeyframeVelocity(const SE3& T_kf_f, double t_s, KeyframeSlot* slot);
  // `brightness_old_f`: the image's brightness against the current keyframe's. `rows`: a raw
  // keyframe's rolling-shutter motion (velocity in the current keyframe's units; no motion: a
  // global-shutter or rectified image).
  void MakeKeyframe(const ImageF& image, double t_s, const SE3& T_kf_f,
                    const SE3TrackingResult& tracking, const AffineBrightness& brightness_old_f,
                    bool rectified, const std::vector<uint8_t>& valid,
                    const KeyframeRowMotion& rows = {});
  // A view of the slot. Synchronous (`snapshot` false): with its tracking reference (built if
  // stale), pointing into the slot's depth. Threaded: a snapshot, a copy of the depth arrays the
  // reference and the keyframe decision need and no reference yet: the tracking thread builds
  // it (WithReference), so that the mapping thread, the slower of the two, does the depth
  // updates alone.
  std::shared_ptr<const KeyframeView> MakeView(KeyframeSlot& slot, bool snapshot);
  // A depth buffer for a snapshot: a recycled one that no view holds any more, or a new one.
  std::shared_ptr<DepthMap> SnapshotBuffer();
  // Tracking thread: the snapshot with its tracking reference built.
  std::shared_ptr<const KeyframeView> WithReference(const KeyframeView& snapshot);
  void PublishView(KeyframeSlot& slot);  // threaded: a new snapshot for tracking
  const TrackingReference& Reference(KeyframeSlot& slot);
  void MappingLoop();

  // --- Optimisation stage ---
  void GraphStage(const GraphJob& job);
  // `reference`: the slot's clean tracking reference when the caller has one (else built).
  void FinishKeyframe(KeyframeSlot& slot, std::shared_ptr<const TrackingReference> reference);
  void AddConstraint(KeyframeSlot& a, KeyframeSlot& b, const loop::KeyframeAlignmentData& db,
                     bool to_parent, bool* loop_closed);
  // A finished keyframe's alignment data, from alignment_cache_ or built (and cached).
  std::shared_ptr<const loop::KeyframeAlignmentData> AlignmentData(
      const KeyframeSlot& slot, std::shared_ptr<const TrackingReference> reference = nullptr);
  void OptimiseGraph();
  void GraphLoop();

  SE3 WorldPose(const KeyframeSlot& slot, const SE3& T_kf_f) const;  // caller holds graph_mutex_
  Sim3 PoseOf(int keyframe_index) const;                             // locks graph_mutex_
  KeyframeSlot* Slot(int keyframe_index) const;                      // locks graph_mutex_

  struct FrameRecord {
    double t_s = 0;
    int keyframe = -1;  // index into keyframes_, or −1: T is a fixed world pose (before a re-init)
    SE3 T;              // T_kf_f, or T_w_c when keyframe == −1
  };

  SystemOptions options_;
  // The depth options of the mapping stage: options_.depth, with RunnerOptions'
  // mapping_depth_threads in the threaded runner.
  depth::DepthOptions mapping_depth_;
  SE3Tracker tracker_;
  SE3Tracker extra_pass_tracker_;  // the extra rectify passes' (RollingShutterOptions)
  RsSE3Tracker rs_tracker_;        // aware mode (tracking stage)
  std::vector<std::unique_ptr<KeyframeSlot>> keyframes_;  // index == id (graph_mutex_)
  mutable std::mutex graph_mutex_;
  int current_ = -1;  // index into keyframes_ of the keyframe being refined (mapping)
  std::vector<optim::PoseGraphEdge> edges_;  // optimisation
  int newest_in_graph_ = -1;  // newest keyframe id the graph has an edge or the gauge for
  std::vector<FrameRecord> frame_records_;
  int finished_since_optimisation_ = 0;
  // Optimisation: alignment data of recently used finished keyframes, most recent last
  // (LoopOptions::alignment_cache_keyframes).
  std::deque<std::pair<int, std::shared_ptr<const loop::KeyframeAlignmentData>>> alignment_cache_;
  std::vector<Observer*> observers_;
  SystemStats stats_;

  // Tracking: the view tracked against; and the keyframe it asked for, until that one is seen.
  std::shared_ptr<const KeyframeView> view_;
  int requested_from_ = -1;  // id of the keyframe a pending new-keyframe request came from
  // Threaded: the last view (a snapshot) the mapping thread made; the one view_ was built from.
  std::shared_ptr<const KeyframeView> published_view_;
  std::shared_ptr<const KeyframeView> synced_snapshot_;
  // Threaded, mapping: the snapshots' depth buffers, reused once no view holds them.
  std::vector<std::shared_ptr<DepthMap>> snapshot_buffers_;
  std::mutex view_mutex_;
  std::condition_variable view_cv_;  // a view was published
  // Threaded: queues and threads; jobs pushed and not yet done (WaitIdle).
  std::unique_ptr<BoundedQueue<MappingJob>> mapping_queue_;
  std::unique_ptr<BoundedQueue<GraphJob>> graph_queue_;
  std::thread mapping_thread_, graph_thread_;
  std::mutex idle_mutex_;
  std::condition_variable idle_cv_;
  int jobs_in_flight_ = 0;
  int mapping_jobs_in_flight_ = 0;
  std::exception_ptr worker_error_;  // the first exception of a worker, rethrown by Finish
  bool finished_ = false;

  // Motion model, in the current keyframe's frame and units.
  bool have_last_ = false, have_prev_ = false;
  SE3 last_T_kf_f_, prev_T_kf_f_;
  double last_t_s_ = 0, prev_t_s_ = 0;
  SE3 last_T_w_c_;  // last pose written (for relocalisation)
  AffineBrightness affine_;
  int frames_since_init_ = 0;
  std::optional<DepthMap> initial_depth_;  // SetInitialDepth's, for the first Initialise
  int consecutive_lost_ = 0;
  std::deque<double> recent_costs_;  // final costs of the last good frames (LossOptions)
  double last_fed_t_s_ = -1e300;
  ImageF last_image_;
  // RollingShutterOptions::delayed_depth_rectification: the depth update waiting for the next
  // frame's pose (null: none).
  std::unique_ptr<MappingJob> held_job_;
  ImageF last_rerectified_;
  std::function<SE3(double)> known_T_w_c_at_;  // SetKnownMotion
  double known_plane_depth_ = 1.0;
  bool known_every_row_ = false;              // SetKnownMotion
  std::function<ImageF(double)> known_z_at_;  // SetKnownDepth
  std::deque<StampedPose> recent_T_w_c_;      // last tracked poses, oldest first (velocity source)
  OracleInputs oracle_;                       // SetOracle
  mutable int oracle_z_keyframe_ = -1;        // the keyframe oracle_z_ belongs to
  mutable bool oracle_z_raw_ = false;         // ... and whether it is its raw depth
  mutable ImageF oracle_z_;
  std::unique_ptr<RsSE3Tracker> oracle_tracker_;  // SetOracle's velocity
  std::vector<OracleDepthRecord> oracle_depth_records_;
  void RecordOracleDepth(const KeyframeSlot& slot, bool final);
};

}  // namespace rsslam::system
