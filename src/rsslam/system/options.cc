#include "rsslam/system/options.h"

#include <cmath>

#include "rsslam/system/observer.h"
#include "rsslam/util/error.h"

namespace rsslam::system {

const char* ToString(RollingShutterMode mode) {
  switch (mode) {
    case RollingShutterMode::kOff:
      return "off";
    case RollingShutterMode::kRectifyRotation:
      return "rectify-rotation";
    case RollingShutterMode::kRectify:
      return "rectify";
    case RollingShutterMode::kAware:
      return "aware";
  }
  return "?";
}

RollingShutterMode ParseRollingShutterMode(const std::string& s) {
  if (s == "off") return RollingShutterMode::kOff;
  if (s == "rectify-rotation") return RollingShutterMode::kRectifyRotation;
  if (s == "rectify") return RollingShutterMode::kRectify;
  if (s == "aware") return RollingShutterMode::kAware;
  throw InputError(
      "", 0,
      "--rolling-shutter: expected off, rectify-rotation, rectify or aware, found '" + s + "'");
}

const char* ToString(RsMotionSource source) {
  return source == RsMotionSource::kKeyframe ? "keyframe" : "velocity";
}

RsMotionSource ParseRsMotionSource(const std::string& s) {
  if (s == "keyframe") return RsMotionSource::kKeyframe;
  if (s == "velocity") return RsMotionSource::kVelocity;
  throw InputError("", 0, "--rs-motion: expected keyframe or velocity, found '" + s + "'");
}

const char* ToString(RsTranslationDepth depth) {
  return depth == RsTranslationDepth::kPlane ? "plane" : "keyframe";
}

RsTranslationDepth ParseRsTranslationDepth(const std::string& s) {
  if (s == "plane") return RsTranslationDepth::kPlane;
  if (s == "keyframe") return RsTranslationDepth::kKeyframe;
  throw InputError("", 0, "--rs-depth: expected plane or keyframe, found '" + s + "'");
}

const char* ToString(RsAwareDepth depth) {
  return depth == RsAwareDepth::kRectified ? "rectified" : "rows";
}

RsAwareDepth ParseRsAwareDepth(const std::string& s) {
  if (s == "rectified") return RsAwareDepth::kRectified;
  if (s == "rows") return RsAwareDepth::kRows;
  throw InputError("", 0, "--rs-aware-depth: expected rectified or rows, found '" + s + "'");
}

const char* ToString(RsAwareKeyframe keyframe) {
  return keyframe == RsAwareKeyframe::kRectified ? "rectified" : "raw";
}

RsAwareKeyframe ParseRsAwareKeyframe(const std::string& s) {
  if (s == "rectified") return RsAwareKeyframe::kRectified;
  if (s == "raw") return RsAwareKeyframe::kRaw;
  throw InputError("", 0, "--rs-aware-keyframe: expected rectified or raw, found '" + s + "'");
}

void RollingShutterOptions::Check() const {
  if (extra_iterations < 0 || extra_iterations > 10)
    throw InputError("", 0, "rolling shutter: extra iterations must be in [0, 10]");
  if (!(velocity_window_s > 0) || velocity_window_s > 10 || !(bootstrap_velocity_window_s > 0) ||
      bootstrap_velocity_window_s > 10 || !(extra_pass_velocity_window_s > 0) ||
      extra_pass_velocity_window_s > 10)
    throw InputError("", 0, "rolling shutter: velocity window must be in (0, 10] s");
  if (invalid_margin_px < 0 || invalid_margin_px > 16)
    throw InputError("", 0, "rolling shutter: invalid_margin_px must be in [0, 16]");
  depth_grid.Check();
  if (!(aware_prior_weight_v >= 0) || !(aware_prior_weight_w >= 0) ||
      !std::isfinite(aware_prior_weight_v) || !std::isfinite(aware_prior_weight_w))
    throw InputError("", 0, "rolling shutter: aware prior weights must be finite and >= 0");
  if (!(aware_motion_prior_weight_v >= 0) || !(aware_motion_prior_weight_w >= 0) ||
      !std::isfinite(aware_motion_prior_weight_v) || !std::isfinite(aware_motion_prior_weight_w))
    throw InputError("", 0, "rolling shutter: aware motion prior weights must be finite and >= 0");
  if (!(aware_motion_window_s >= 0) || !std::isfinite(aware_motion_window_s))
    throw InputError("", 0, "rolling shutter: aware_motion_window_s must be finite and >= 0");
  if (!std::isfinite(raw_keyframe_velocity_max_dt_s))
    throw InputError("", 0, "rolling shutter: raw_keyframe_velocity_max_dt_s must be finite");
  if (!(aware_motion_trend >= 0) || !std::isfinite(aware_motion_trend) ||
      !(aware_motion_trend_window_s >= 0) || !std::isfinite(aware_motion_trend_window_s))
    throw InputError("", 0,
                     "rolling shutter: aware_motion_trend and its window must be finite and >= 0");
  if (!(aware_motion_trend_fit_window_s >= 0) || !std::isfinite(aware_motion_trend_fit_window_s) ||
      !(aware_motion_trend_fit_max_rms_rad >= 0) ||
      !std::isfinite(aware_motion_trend_fit_max_rms_rad))
    throw InputError("", 0,
                     "rolling shutter: aware_motion_trend_fit_window_s and _max_rms_rad must be "
                     "finite and >= 0");
  if (!(aware_motion_huber_v >= 0) || !(aware_motion_huber_w >= 0) ||
      !std::isfinite(aware_motion_huber_v) || !std::isfinite(aware_motion_huber_w))
    throw InputError("", 0, "rolling shutter: aware motion Huber thresholds must be finite, >= 0");
  if (aware_free_velocity_coarsest_level < -1)
    throw InputError("", 0, "rolling shutter: aware_free_velocity_coarsest_level must be >= -1");
  rectifier.Check();
}

void RelocalisationOptions::Check() const {
  if (max_candidates < 1) throw InputError("", 0, "relocalisation: max_candidates must be >= 1");
}

void LossOptions::Check() const {
  if (!(max_cost_over_median >= 1))
    throw InputError("", 0, "loss.max_cost_over_median must be >= 1");
  if (cost_history_frames < 1) throw InputError("", 0, "loss.cost_history_frames must be >= 1");
}

void LoopOptions::Check() const {
  if (optimise_every_keyframes < 1)
    throw InputError("", 0, "loop: optimise_every_keyframes must be >= 1");
  if (min_loop_id_gap < 1) throw InputError("", 0, "loop: min_loop_id_gap must be >= 1");
  if (alignment_cache_keyframes < 0)
    throw InputError("", 0, "loop: alignment_cache_keyframes must be >= 0");
  constraints.Check();
}

const char* ToString(RunnerMode mode) {
  return mode == RunnerMode::kThreaded ? "threaded" : "sync";
}

RunnerMode ParseRunnerMode(const std::string& s) {
  if (s == "sync") return RunnerMode::kSynchronous;
  if (s == "threaded") return RunnerMode::kThreaded;
  throw InputError("", 0, "unknown runner '" + s + "' (expected sync or threaded)");
}

void RunnerOptions::Check() const {
  if (mapping_queue_frames < 1)
    throw InputError("", 0, "runner: mapping_queue_frames must be >= 1");
  if (max_mapping_lag_frames < -1)
    throw InputError("", 0, "runner: max_mapping_lag_frames must be >= -1");
  if (mapping_depth_threads < 1 || mapping_depth_threads > 64)
    throw InputError("", 0, "runner: mapping_depth_threads must be in [1, 64]");
  if (graph_thread_nice < 0 || graph_thread_nice > 19)
    throw InputError("", 0, "runner: graph_thread_nice must be in [0, 19]");
}

void BootstrapReplayOptions::Check() const {
  if (frames < 0) throw InputError("", 0, "bootstrap replay: frames must be >= 0");
  if (max_keyframes < 1) throw InputError("", 0, "bootstrap replay: max_keyframes must be >= 1");
  if (!(min_coverage >= 0 && min_coverage <= 1))
    throw InputError("", 0, "bootstrap replay: min_coverage must be in [0, 1]");
}

void SystemOptions::Check() const {
  const std::string cam = camera.Problem();
  if (!cam.empty()) throw InputError("", 0, "camera: " + cam);
  const std::string rs = timing.Problem();
  if (!rs.empty()) throw InputError("", 0, "rolling shutter timing: " + rs);
  if (bootstrap_frames < 0) throw InputError("", 0, "bootstrap_frames must be >= 0");
  if (!(bootstrap_keyframe_max_usage >= 0 && bootstrap_keyframe_max_usage <= 1)) {
    throw InputError("", 0, "bootstrap_keyframe_max_usage must be in [0, 1]");
  }
  if (bootstrap_keyframe_updates < 0) {
    throw InputError("", 0, "bootstrap_keyframe_updates must be >= 0");
  }
  if (!(min_textured_fraction >= 0.0 && min_textured_fraction < 1.0))
    throw InputError("", 0, "min_textured_fraction must be in [0, 1)");
  reference.Check();
  bootstrap_replay.Check();
  tracking.Check();
  recovery.Check();
  depth.Check();
  keyframes.Check();
  pose_graph.Check();
  rolling_shutter.Check();
  relocalisation.Check();
  loss.Check();
  loop.Check();
  runner.Check();
  if (rolling_shutter.extra_pass_coarsest_level < -1 ||
      rolling_shutter.extra_pass_coarsest_level > tracking.coarsest_level ||
      (rolling_shutter.extra_pass_coarsest_level >= 0 &&
       rolling_shutter.extra_pass_coarsest_level < tracking.finest_level))
    throw InputError("", 0,
                     "rolling shutter: extra_pass_coarsest_level must be -1 or in [finest_level, "
                     "coarsest_level] of tracking");
  if (tracking.coarsest_level >= reference.num_levels)
    throw InputError("", 0, "tracking: coarsest level must be below the number of pyramid levels");
  if ((camera.width >> (reference.num_levels - 1)) < 8 ||
      (camera.height >> (reference.num_levels - 1)) < 8)
    throw InputError("", 0, "image too small for the pyramid (coarsest level below 8 px)");
}

const char* ToString(FrameState state) {
  switch (state) {
    case FrameState::kTracked:
      return "tracked";
    case FrameState::kLost:
      return "lost";
    case FrameState::kRelocalised:
      return "relocalised";
    case FrameState::kInitialised:
      return "initialised";
  }
  return "?";
}

}  // namespace rsslam::system
