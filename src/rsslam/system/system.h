// The SLAM system facade: feed frames, get poses (DESIGN.md §2; LSD-SLAM's SlamSystem without its
// threads and globals). Synchronous: everything runs in the caller's thread, in order, so a run
// is bit-reproducible for a given seed. The threaded runner (threaded_runner.h) drives the same
// stages from three threads.
//
// Per frame: [rectify rows with the predicted motion] → track against the current keyframe
// (SE(3) direct alignment, with recovery guesses) → either refine the keyframe's depth with the
// frame (small-baseline stereo) or make the frame the new keyframe (propagate depth, normalise its
// scale, add an odometry edge to the pose graph). The keyframe it replaces is then finished: its
// Sim(3) constraints to its parent and to nearby keyframes (loop closures) are added and the pose
// graph is optimised, moving keyframe world poses only (LoopOptions). A frame whose tracking is
// lost is reported lost, never written as tracked; the following frames try to relocalise
// against nearby keyframes.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "rsslam/geometry/trajectory.h"
#include "rsslam/image/image.h"
#include "rsslam/io/ply.h"
#include "rsslam/loop/constraints.h"
#include "rsslam/map/keyframe.h"
#include "rsslam/optim/pose_graph.h"
#include "rsslam/system/observer.h"
#include "rsslam/system/options.h"
#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/tracking_reference.h"

namespace rsslam::system {

struct StageTimes {
  double rectify_s = 0, track_s = 0, depth_s = 0, keyframe_s = 0, graph_s = 0;
  double constraints_s = 0;  // Sim(3) constraint search (candidates, alignments, checks)
};

struct SystemStats {
  int64_t frames = 0;
  int64_t tracked = 0;           // written with a pose (includes relocalised and the first frame)
  int64_t lost = 0;              // reported lost
  int64_t relocalised = 0;       // frames that recovered against a keyframe after a loss
  int64_t recovery_guesses = 0;  // frames that needed an alternative initial guess
  int64_t keyframes = 0;
  int64_t depth_updates = 0;
  int64_t depth_skipped = 0;  // frames that gave too little baseline for stereo
  int64_t graph_edges = 0;
  int64_t sim3_constraints = 0;      // accepted Sim(3) constraints (parent, neighbours, loops)
  int64_t loop_constraints = 0;      // of those, between keyframes far apart in id (loops)
  int64_t rejected_constraints = 0;  // pairs whose alignment was lost or failed the check
  int64_t graph_optimisations = 0;   // pose-graph solves (incremental and final)
  int64_t rejected_frames = 0;  // frames of the wrong size (counted, not processed)
  int64_t reinitialisations = 0;  // restarts after tracking diverged during the bootstrap
  StageTimes times;
};

class System {
 public:
  explicit System(const SystemOptions& options);  // options.Check() is called
  ~System();
  System(const System&) = delete;
  System& operator=(const System&) = delete;

  // Observers are not owned and must outlive the system.
  void AddObserver(Observer* observer);

  // Processes one frame: `image` is grey, undistorted, of the options' camera size (another size
  // is rejected: counted and reported lost). `t_s` is the first-row time; times must increase.
  FrameResult Feed(int64_t index, double t_s, const ImageF& image);

  // Final pose-graph optimisation. Call once after the last frame.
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
  void SetKnownMotion(std::function<SE3(double)> T_w_c_at, double plane_depth);

  // The image that tracking and depth used for the last frame (rectified in RS modes).
  const ImageF& last_processed_image() const { return last_image_; }
  int num_keyframes() const { return static_cast<int>(keyframes_.size()); }

 private:
  struct KeyframeSlot;

  FrameResult Initialise(int64_t index, double t_s, const ImageF& image);
  SE3 PredictPose(double t_s) const;
  ImageF Rectify(const ImageF& raw, double t_s, const SE3& T_kf_f) const;
  ImageF RectifyWithKnownMotion(const ImageF& raw, double t_s) const;  // SetKnownMotion's
  void RememberPose(double t_s, const SE3& T_w_c);
  const TrackingReference& Reference(KeyframeSlot& slot);
  bool TryRelocalise(int64_t index, double t_s, const ImageF& image, FrameResult* result);
  void MakeKeyframe(const ImageF& image, double t_s, const SE3& T_kf_f,
                    const SE3TrackingResult& tracking);
  void AcceptPose(double t_s, const SE3& T_kf_f);
  SE3 WorldPose(const KeyframeSlot& slot, const SE3& T_kf_f) const;
  // The tracker's cost limit for the next frame (LossOptions), from recent_costs_.
  double CostLimit() const;
  void RememberCost(double final_cost);
  void FinishKeyframe(KeyframeSlot& slot);
  void AddConstraint(KeyframeSlot& a, KeyframeSlot& b, const loop::KeyframeAlignmentData& db,
                     bool to_parent, bool* loop_closed);
  void OptimiseGraph();
  void Notify(const FrameResult& r);
  // Remembers a written frame relative to its keyframe (for FrameTrajectory).
  void RecordFrame(const FrameResult& r);

  struct FrameRecord {
    double t_s = 0;
    int keyframe = -1;  // index into keyframes_, or −1: T is a fixed world pose (before a re-init)
    SE3 T;              // T_kf_f, or T_w_c when keyframe == −1
  };

  SystemOptions options_;
  SE3Tracker tracker_;
  std::vector<std::unique_ptr<KeyframeSlot>> keyframes_;
  int current_ = -1;  // index into keyframes_
  std::vector<optim::PoseGraphEdge> edges_;
  std::vector<FrameRecord> frame_records_;
  int finished_since_optimisation_ = 0;
  std::vector<Observer*> observers_;
  SystemStats stats_;

  // Motion model, in the current keyframe's frame and units.
  bool have_last_ = false, have_prev_ = false;
  SE3 last_T_kf_f_, prev_T_kf_f_;
  double last_t_s_ = 0, prev_t_s_ = 0;
  SE3 last_T_w_c_;  // last pose written (for relocalisation)
  AffineBrightness affine_;
  int frames_since_init_ = 0;
  int consecutive_lost_ = 0;
  std::deque<double> recent_costs_;  // final costs of the last good frames (LossOptions)
  double last_fed_t_s_ = -1e300;
  ImageF last_image_;
  std::function<SE3(double)> known_T_w_c_at_;  // SetKnownMotion
  double known_plane_depth_ = 1.0;
  std::deque<StampedPose> recent_T_w_c_;  // last tracked poses, oldest first (velocity source)
};

}  // namespace rsslam::system
