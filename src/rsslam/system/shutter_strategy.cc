#include "rsslam/system/shutter_strategy.h"

#include <algorithm>
#include <optional>

#include "rsslam/rs/depth_grid.h"
#include "rsslam/rs/motion.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/tracking/rs_projection.h"
#include "rsslam/tracking/rs_se3_tracker.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_recovery.h"
#include "rsslam/util/timer.h"

namespace rsslam::system {
namespace {

// One pyramid and gradients per processed image, shared by tracking and the depth update.
Frame BuildFrame(const SystemOptions& o, const FrameInput& in, const ImageF& processed) {
  return Frame::Build(static_cast<int>(in.index), in.t_s, processed, o.camera,
                      o.tracking.reference.num_levels);
}

// Tracks `tframe` from the prediction, with the recovery guesses when that is lost.
void TrackPlain(const SystemOptions& o, SE3Tracker* tracker, const FrameInput& in,
                const TrackingFrame& tframe, TrackedFrame* out) {
  tracker->SetMaxFinalCost(in.cost_limit);
  const RecoveryOutcome outcome =
      TrackWithRecovery(*tracker, *in.view->reference, tframe, in.T_kf_pred,
                        in.motion->last_T_kf_f(), in.affine, o.tracking.recovery);
  out->needed_recovery = outcome.guess_index != 0;
  out->tracking = outcome.result;
}

// The tracker's pyramid of an image straight from it: the same levels and gradients as
// TrackingFrame::Build of BuildFrame's frame, without the frame's own gradient images.
TrackingFrame TrackingFrameOf(const SystemOptions& o, const ImageF& image) {
  return TrackingFrame::Build(image, o.camera, o.tracking.reference.num_levels,
                              o.tracking.tracker.schedule.finest_level);
}

class GlobalShutter : public ShutterStrategy {
 public:
  explicit GlobalShutter(const SystemOptions& o) : o_(o), tracker_(o.tracking.tracker) {}
  TrackedFrame Track(const FrameInput& in) override {
    TrackedFrame out;
    Stopwatch watch;
    out.processed = *in.raw;
    out.frame = BuildFrame(o_, in, out.processed);
    TrackPlain(o_, &tracker_, in,
               TrackingFrame::Build(out.frame, o_.tracking.tracker.schedule.finest_level), &out);
    out.track_s = watch.ElapsedSeconds();
    return out;
  }
  bool rectifies() const override { return false; }

 private:
  const SystemOptions& o_;
  SE3Tracker tracker_;
};

// The thesis' method (§3.1) with a velocity of recent frames, and extra passes.
class Rectify : public ShutterStrategy {
 public:
  Rectify(const SystemOptions& o, ExperimentHooks* hooks)
      : o_(o), hooks_(hooks), tracker_(o.tracking.tracker) {}

  TrackedFrame Track(const FrameInput& in) override {
    TrackedFrame out;
    Stopwatch watch;
    const std::optional<ImageF> given = hooks_->Rectify(in.t_s, *in.raw);
    out.processed = given ? *given : RectifyAt(in, in.T_kf_pred);
    out.rectify_s += watch.ElapsedSeconds();
    watch.Restart();
    TrackPlain(o_, &tracker_, in, TrackingFrameOf(o_, out.processed), &out);
    out.track_s += watch.ElapsedSeconds();
    // Track → rectify with the tracked pose → track again (beyond the thesis' single pass).
    for (int it = 0;
         !given && !out.tracking.lost && it < o_.rolling_shutter.rectify.extra_iterations; ++it) {
      // The image rectified with the tracked pose is kept even if its re-track is lost (the
      // pose then stays the previous pass').
      watch.Restart();
      out.processed = RectifyAt(in, out.tracking.T_kf_f);
      out.rectify_s += watch.ElapsedSeconds();
      watch.Restart();
      SE3TrackingResult again =
          tracker_.Track(*in.view->reference, TrackingFrameOf(o_, out.processed),
                         out.tracking.T_kf_f, out.tracking.affine);
      out.track_s += watch.ElapsedSeconds();
      if (again.lost) break;
      out.tracking = again;
    }
    // The depth update's frame, once, of the image kept.
    watch.Restart();
    out.frame = BuildFrame(o_, in, out.processed);
    out.track_s += watch.ElapsedSeconds();
    return out;
  }
  bool rectifies() const override { return true; }

 private:
  // The frame rectified for a pose T_kf_f at its first row: the intra-frame motion from the
  // oldest tracked frame of the velocity window to T_kf_f (or, the thesis' source, from the
  // keyframe), the rotation-only (eq. 3.2) or the plane model (eq. 3.5, the plane at the
  // keyframe's mean depth).
  ImageF RectifyAt(const FrameInput& in, const SE3& T_kf_f) const {
    const RollingShutterOptions& rso = o_.rolling_shutter;
    const StampedPose* anchor = in.motion->Anchor(in.t_s, rso.velocity_window_s);
    const rs::IntraFrameMotion motion =
        rso.rectify.motion == RsMotionSource::kVelocity && anchor != nullptr
            ? rs::IntraFrameMotion::FromVelocity(
                  anchor->t, (in.S_w_kf.Inverse() * Sim3(anchor->T_w_c)).ToSE3(), in.t_s, T_kf_f)
            : rs::IntraFrameMotion::FromKeyframe(in.view->t_s, in.t_s, T_kf_f);
    rs::RectifierOptions ro = rso.rectifier;
    ro.model = rso.mode == RollingShutterMode::kRectifyRotation
                   ? rs::RectifyModel::kRotation
                   : rs::RectifyModel::kRotationTranslation;
    ro.plane_depth = ro.plane_depth / std::max(1e-3f, in.view->mean_idepth);
    const rs::RowWarp warp(o_.camera, o_.timing, motion, in.t_s, ro);
    ImageF out;
    rs::RectifyImage(*in.raw, warp, &out);
    return out;
  }

  const SystemOptions& o_;
  ExperimentHooks* hooks_;
  SE3Tracker tracker_;
};

// Pose and velocity with the row in the residual, the velocity tied by a prior to the motion
// since a recent frame (RsSE3TrackerParams::motion_prior_weight_*).
class Aware : public ShutterStrategy {
 public:
  Aware(const SystemOptions& o, ExperimentHooks* hooks)
      : o_(o), hooks_(hooks), tracker_(o.tracking.tracker), rs_tracker_(TrackerOptions(o)) {}

  TrackedFrame Track(const FrameInput& in) override {
    TrackedFrame out;
    Stopwatch watch;
    const TrackingFrame raw =
        TrackingFrame::Build(*in.raw, o_.camera, o_.tracking.reference.num_levels,
                             o_.tracking.tracker.schedule.finest_level);
    out.velocity = PredictVelocity(in);
    out.tracking = TrackHeld(in, raw, &out.velocity);
    if (out.tracking.lost) {
      out.tracking = TrackWithPrior(in, raw, &out.velocity, &out.needed_recovery);
    }
    out.track_s = watch.ElapsedSeconds();
    if (out.tracking.lost) return out;
    // Keyframes are global-shutter geometry: the frame rectified with the tracked motion.
    watch.Restart();
    out.processed = RectifyWithVelocity(in, out.tracking.T_kf_f, out.velocity);
    out.rectify_s = watch.ElapsedSeconds();
    out.raw_rows = true;
    return out;
  }
  bool rectifies() const override { return true; }

 private:
  static RsSE3Tracker::Options TrackerOptions(const SystemOptions& o) {
    RsSE3Tracker::Options r;
    r.base = o.tracking.tracker;
    r.rs = o.rolling_shutter.aware.tracker;
    return r;
  }

  // The constant-velocity prediction (v, ω) in the predicted first-row camera, keyframe units,
  // from the velocity window's anchor to the predicted pose.
  Vec6 PredictVelocity(const FrameInput& in) const {
    const StampedPose* a = in.motion->Anchor(in.t_s, o_.rolling_shutter.velocity_window_s);
    if (a == nullptr) return Vec6::Zero();
    const SE3 T_kf_a = (in.S_w_kf.Inverse() * Sim3(a->T_w_c)).ToSE3();
    return VelocityBetween(a->t, T_kf_a, in.t_s, in.T_kf_pred);
  }

  // The motion prior's anchor (AwareOptions::motion_window_s), keyframe coordinates.
  RsMotionAnchor MotionAnchor(const FrameInput& in) const {
    const StampedPose* a = in.motion->Anchor(in.t_s, o_.rolling_shutter.aware.motion_window_s);
    if (a == nullptr) return {};
    return {(in.S_w_kf.Inverse() * Sim3(a->T_w_c)).ToSE3(), in.t_s - a->t};
  }

  // An experiment's velocity (ExperimentHooks::HeldVelocity) held by a prior far stiffer than
  // the data while the pose is tracked; lost when there is none.
  SE3TrackingResult TrackHeld(const FrameInput& in, const TrackingFrame& raw, Vec6* velocity) {
    SE3TrackingResult none;
    const std::optional<Vec6> held =
        hooks_->HeldVelocity(in.t_s, in.view->id, in.view->t_s, *in.view->depth);
    if (!held) return none;
    if (!held_tracker_) {
      RsSE3Tracker::Options o = TrackerOptions(o_);
      o.rs.velocity_prior_weight_v = o.rs.velocity_prior_weight_w = 1e8;
      o.rs.motion_prior_weight_v = o.rs.motion_prior_weight_w = 0.0;
      held_tracker_ = std::make_unique<RsSE3Tracker>(o);
    }
    *velocity = *held;
    held_tracker_->SetMaxFinalCost(in.cost_limit);
    return held_tracker_
        ->Track(*in.view->reference, raw, o_.timing, in.T_kf_pred, *held, *held, in.affine, {})
        .tracking;
  }

  // From the prediction; when that is lost, the global-shutter recovery guesses find the basin
  // and the aware tracker refines from there (if it is lost again, the global-shutter pose is
  // kept: the rolling shutter's error is smaller than a lost frame's).
  SE3TrackingResult TrackWithPrior(const FrameInput& in, const TrackingFrame& raw, Vec6* velocity,
                                   bool* needed_recovery) {
    const Vec6 nu_pred = *velocity;
    const RsMotionAnchor anchor = MotionAnchor(in);
    const TrackingReference& reference = *in.view->reference;
    rs_tracker_.SetMaxFinalCost(in.cost_limit);
    RsTrackingResult r = rs_tracker_.Track(reference, raw, o_.timing, in.T_kf_pred, nu_pred,
                                           nu_pred, in.affine, anchor);
    if (r.tracking.lost) {
      *needed_recovery = true;
      tracker_.SetMaxFinalCost(in.cost_limit);
      const RecoveryOutcome rec =
          TrackWithRecovery(tracker_, reference, raw, in.T_kf_pred, in.motion->last_T_kf_f(),
                            in.affine, o_.tracking.recovery);
      if (!rec.result.lost) {
        RsTrackingResult again = rs_tracker_.Track(reference, raw, o_.timing, rec.result.T_kf_f,
                                                   nu_pred, nu_pred, rec.result.affine, anchor);
        if (again.tracking.lost) {
          r.tracking = rec.result;
          r.velocity = nu_pred;
        } else {
          r = std::move(again);
        }
      }
    }
    *velocity = r.velocity;
    return r.tracking;
  }

  // The tracked motion over the readout, T_kf_c(τ) = T_kf_f [Exp(τ ω) | τ v]
  // (tracking/rs_projection.h), is rs/motion.h's two-anchor motion between the first and the
  // last row; the full model (eq. 3.5) with each grid node's depth from the keyframe seen from
  // the tracked pose (the plane where it has too little depth).
  ImageF RectifyWithVelocity(const FrameInput& in, const SE3& T_kf_f, const Vec6& velocity) const {
    const RollingShutterOptions& rso = o_.rolling_shutter;
    rs::RectifierOptions ro = rso.rectifier;
    ro.model = rs::RectifyModel::kRotationTranslation;
    ro.plane_depth = ro.plane_depth / std::max(1e-3f, in.view->mean_idepth);
    const double t_r = o_.timing.readout_s;
    const rs::IntraFrameMotion motion(in.t_s, T_kf_f, in.t_s + t_r,
                                      PoseAtRowTime(T_kf_f, velocity, t_r));
    rs::InverseDepthGrid grid = rs::WarpKeyframeDepthToGrid(
        *in.view->depth, o_.camera, T_kf_f.Inverse(), ro.grid_step_px, rso.aware.depth_grid);
    const rs::RowWarp warp(o_.camera, o_.timing, motion, in.t_s, ro, std::move(grid));
    ImageF out;
    rs::RectifyImage(*in.raw, warp, &out);
    return out;
  }

  const SystemOptions& o_;
  ExperimentHooks* hooks_;
  SE3Tracker tracker_;  // the recovery guesses
  RsSE3Tracker rs_tracker_;
  std::unique_ptr<RsSE3Tracker> held_tracker_;  // ExperimentHooks::HeldVelocity
};

}  // namespace

std::unique_ptr<ShutterStrategy> MakeGlobalShutterStrategy(const SystemOptions& options) {
  return std::make_unique<GlobalShutter>(options);
}

std::unique_ptr<ShutterStrategy> MakeShutterStrategy(const SystemOptions& options,
                                                     ExperimentHooks* hooks) {
  const RollingShutterMode mode = options.rolling_shutter.mode;
  if (mode == RollingShutterMode::kOff || options.timing.is_global_shutter()) {
    return MakeGlobalShutterStrategy(options);
  }
  if (mode == RollingShutterMode::kAware) return std::make_unique<Aware>(options, hooks);
  return std::make_unique<Rectify>(options, hooks);
}

}  // namespace rsslam::system
