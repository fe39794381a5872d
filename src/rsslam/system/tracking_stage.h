// The tracking stage (system.h): per frame the checks, the prediction, tracking against the
// current keyframe's view with the run's shutter strategy, loss, relocalisation and the keyframe
// decision, handing a MappingJob on. It runs in the caller's thread and keeps the motion model,
// the cost history and the written frames; it reads the keyframe store and never writes it.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "rsslam/geometry/trajectory.h"
#include "rsslam/system/experiment_hooks.h"
#include "rsslam/system/keyframe_store.h"
#include "rsslam/system/motion_model.h"
#include "rsslam/system/observer.h"
#include "rsslam/system/options.h"
#include "rsslam/system/shutter_strategy.h"
#include "rsslam/system/stage_types.h"

namespace rsslam::system {

class TrackingStage {
 public:
  TrackingStage(const SystemOptions& options, const KeyframeStore* store, SystemStats* stats,
                ExperimentHooks* hooks);

  // What a frame needs first. kDone: rejected (wrong size, time not increasing) or without
  // texture; `r` is final.
  enum class Need { kDone, kMap, kRelocalisation, kTracking };
  Need Admit(int64_t index, double t_s, const ImageF& image, FrameResult* r);

  // kTracking, against the view set last. False: tracking diverged while the random initial
  // depth was converging, and the map must start again from this frame (r, job untouched).
  bool Track(int64_t index, double t_s, const ImageF& image, FrameResult* r, MappingJob* job);

  // kRelocalisation: a keyframe the frame tracks against, of the nearest to the last written
  // pose or, when none of those, of a sweep over the map; nullopt when none does (`r` then says
  // lost).
  struct Relocalisation {
    int keyframe_id = -1;
    SE3TrackingResult tracking;
  };
  std::optional<Relocalisation> Relocalise(double t_s, const ImageF& image, FrameResult* r);
  // ... and once the view is that keyframe's: the frame's result.
  void Relocalised(double t_s, const ImageF& image, const Relocalisation& found, FrameResult* r);

  // A map was started at this frame: its first keyframe `id`, at the last written pose.
  // `seeded`: its depth has converged already (no bootstrap).
  FrameResult Started(int64_t index, double t_s, const ImageF& image, int keyframe_id,
                      bool seeded);
  // Before a new map: written frames keep their world poses.
  void DetachFrameRecords();

  // The view to track against; a newly made keyframe the stage asked for moves its motion model.
  void SetView(std::shared_ptr<const KeyframeView> view);
  void ResetView();
  const KeyframeView* view() const { return view_.get(); }

  void Record(const FrameResult& r);   // a result, for FrameTrajectory
  Trajectory FrameTrajectory() const;  // through the keyframes' current poses
  const SE3& last_T_w_c() const { return last_T_w_c_; }
  const ImageF& last_image() const { return last_image_; }
  // Frames since the map was started (the bootstrap's count).
  int frames_since_init() const { return frames_since_init_; }

 private:
  struct FrameRecord {
    double t_s = 0;
    int keyframe = -1;  // id, or −1: T is a fixed world pose (before a re-initialisation)
    SE3 T;              // T_kf_f, or T_w_c when keyframe == −1
  };

  FrameInput Input(int64_t index, double t_s, const ImageF& image) const;
  // The keyframe decision and the job (r is the tracked frame's result).
  void Decide(int64_t index, double t_s, const ImageF& image, bool bootstrap, bool rs_active,
              TrackedFrame tracked, FrameResult* r, MappingJob* job);
  // The tracker's cost limit for the next frame (TrackingOptions::max_cost_over_median).
  double CostLimit() const;
  void RememberCost(double final_cost);
  // Relocalisation's brightness guess for a frame like the last tracked one against `slot`.
  AffineBrightness BrightnessGuess(const KeyframeSlot& slot) const;
  // Relocalisation's candidates: the keyframes nearest (camera centre) to the last written pose,
  // nearest first; the sweep's next ones (by id, wrapping round), leaving out `nearest`.
  std::vector<int> NearestKeyframes() const;
  std::vector<int> SweepKeyframes(const std::vector<int>& nearest);
  // Tracks `frame` against keyframe `id` from the last written pose (or the motion model's
  // prediction when it is the keyframe lost against), else from the keyframe's own pose.
  std::optional<Relocalisation> TryRelocalise(int id, const TrackingFrame& frame, double t_s,
                                              bool from_last_pose);
  // A sweep's hit comes from a far guess, where a wrong minimum can pass the loss test: it is
  // kept only when the frame also tracks against a neighbour (parent, else a child) to the same
  // pose, as LSD-SLAM's relocaliser checks its neighbours.
  bool ConfirmedByNeighbour(const Relocalisation& hit, const TrackingFrame& frame);

  const SystemOptions& options_;
  const KeyframeStore* store_;
  SystemStats* stats_;
  ExperimentHooks* hooks_;
  std::unique_ptr<ShutterStrategy> global_shutter_;  // every mode's bootstrap
  std::unique_ptr<ShutterStrategy> strategy_;        // after it
  SE3Tracker tracker_;                               // relocalisation
  const depth::KeyframeSelectionOptions keyframes_;  // the back end's (KeyframeSelection)
  MotionModel motion_;
  std::shared_ptr<const KeyframeView> view_;
  int requested_from_ = -1;  // id of the keyframe a pending new-keyframe request came from
  // The residual rule's reference: the final cost of the first frame tracked on the view since
  // it was set (none until then).
  std::optional<double> first_final_cost_;
  AffineBrightness affine_;  // the last frame's brightness against its keyframe
  int frames_since_init_ = 0;
  int consecutive_lost_ = 0;
  int sweep_next_ = 0;  // relocalisation: the keyframe id the sweep goes on from
  std::deque<double> recent_costs_;  // final costs of the last good frames
  double last_fed_t_s_ = -1e300;
  SE3 last_T_w_c_;  // last pose written (relocalisation's start, a new map's origin)
  ImageF last_image_;
  std::vector<FrameRecord> frame_records_;
};

}  // namespace rsslam::system
