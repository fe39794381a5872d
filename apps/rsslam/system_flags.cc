#include "system_flags.h"

#include "rsslam/util/error.h"

namespace rsslam::app {

void AddSystemFlags(CLI::App* sub, SystemFlags* flags) {
  sub->add_option("--rolling-shutter", flags->rolling_shutter,
                  "off | rectify-rotation | rectify (rectify rows with the predicted motion, "
                  "then track) | aware (track the raw frame with pose and velocity, the row in "
                  "the residual; rectify with the tracked motion for depth and keyframes)")
      ->capture_default_str();
  sub->add_option("--rs-motion", flags->rs_motion,
                  "keyframe (the thesis: constant velocity since the keyframe) | velocity "
                  "(local velocity of the last tracked frames)")
      ->capture_default_str();
  sub->add_option("--rs-iterations", flags->rs_iterations,
                  "Extra rectify-and-track passes with the tracked pose")
      ->capture_default_str();
  sub->add_option("--rs-extra-coarsest-level", flags->rs_extra_coarsest_level,
                  "Pyramid level the extra passes start from (-1: the full coarse-to-fine range)")
      ->capture_default_str();
  sub->add_option("--rs-extra-window", flags->rs_extra_window_s,
                  "Velocity window of the extra passes' rectification, in seconds")
      ->capture_default_str();
  sub->add_flag("--rs-delayed-depth", flags->rs_delayed_depth,
                "Rectify each depth update's frame again with the motion to the next tracked "
                "frame before refining the keyframe with it (one frame later)");
  sub->add_option("--rs-depth", flags->rs_depth,
                  "Depth of the translation model (rectify): keyframe (per pixel, the "
                  "keyframe's depth moved into the frame) | plane (eq. 3.5, one plane at the "
                  "keyframe's mean depth)")
      ->capture_default_str();
  sub->add_option("--rs-interpolation", flags->rs_interpolation,
                  "How the rectifier samples the rolling-shutter image: bilinear | bicubic "
                  "(Catmull-Rom: keeps fine detail that bilinear resampling blurs)")
      ->capture_default_str();
  sub->add_option("--rs-relocalise", flags->rs_relocalise,
                  "Lost frames in rectify modes are relocalised rectified (rotation rate of the "
                  "last tracked frames) | raw")
      ->capture_default_str();
  sub->add_option("--rs-aware-prior-v", flags->rs_aware_prior_v,
                  "Aware mode: weight of the constant-velocity prior on the translational "
                  "velocity, per (keyframe unit/s)^2")
      ->capture_default_str();
  sub->add_option("--rs-aware-prior-w", flags->rs_aware_prior_w,
                  "Aware mode: weight of the constant-velocity prior on the angular velocity, "
                  "per (rad/s)^2")
      ->capture_default_str();
  sub->add_flag("--rs-aware-next-velocity,!--no-rs-aware-next-velocity",
                flags->rs_aware_next_velocity,
                "Aware mode: the depth update and new keyframes use the motion between the "
                "frame's tracked pose and the next frame's as the velocity (the mapping work waits "
                "one frame)");
  sub->add_option("--rs-aware-next-velocity-max-dt", flags->rs_aware_next_velocity_max_dt,
                  "Aware mode, --rs-aware-next-velocity: the longest gap to the next frame (s; "
                  "0: the mapping work waits, but with the tracked velocity)")
      ->capture_default_str();
  sub->add_option("--rs-aware-next-velocity-for", flags->rs_aware_next_velocity_for,
                  "Aware mode, --rs-aware-next-velocity: all | depth (updates only) | keyframes")
      ->capture_default_str();
  sub->add_option("--rs-aware-depth", flags->rs_aware_depth,
                  "Aware mode: the depth update searches the frame rectified with the tracked "
                  "motion (rectified) or the raw frame with the pose of each match's row (rows)")
      ->capture_default_str();
  sub->add_option("--rs-aware-keyframe", flags->rs_aware_keyframe,
                  "Aware mode: new keyframes are the frame rectified with the tracked motion "
                  "(rectified) or the raw frame with its tracked velocity, each pixel seen from "
                  "its row's camera (raw)")
      ->capture_default_str();
  sub->add_option("--rs-raw-keyframe-velocity-dt", flags->rs_raw_keyframe_velocity_dt,
                  "Aware mode, raw keyframes: replace a keyframe's tracked velocity by the motion "
                  "to the next frame when it comes at most this many seconds later (0: off)")
      ->capture_default_str();
  sub->add_option("--rs-aware-motion-prior-v", flags->rs_aware_motion_prior_v,
                  "Aware mode: weight of the prior tying the translational velocity to the "
                  "motion from the anchor frame to the pose being tracked, per (keyframe unit/s)^2")
      ->capture_default_str();
  sub->add_option("--rs-aware-motion-prior-w", flags->rs_aware_motion_prior_w,
                  "Aware mode: the same on the angular velocity, per (rad/s)^2")
      ->capture_default_str();
  sub->add_option("--rs-aware-motion-window", flags->rs_aware_motion_window,
                  "Aware mode: the motion prior's anchor is the oldest tracked frame at most this "
                  "many seconds back (0: the last tracked frame)")
      ->capture_default_str();
  sub->add_option("--rs-aware-motion-trend", flags->rs_aware_motion_trend,
                  "Aware mode: gain of the motion prior's trend (1: its target is extrapolated "
                  "linearly to the middle of the readout from the mean velocities since the "
                  "anchor and before it; 0: the mean velocity since the anchor)")
      ->capture_default_str();
  sub->add_option("--rs-aware-motion-trend-window", flags->rs_aware_motion_trend_window,
                  "Aware mode: the trend's earlier frame is the oldest tracked frame at most this "
                  "many seconds before the anchor (0: the last one before it)")
      ->capture_default_str();
  sub->add_option("--rs-aware-motion-trend-fit-window", flags->rs_aware_motion_trend_fit_window,
                  "Aware mode: the trend's acceleration is fitted to the tracked frames at most "
                  "this many seconds before the frame (0: the line through two anchors' means)")
      ->capture_default_str();
  sub->add_option("--rs-aware-motion-trend-fit-max-rms", flags->rs_aware_motion_trend_fit_max_rms,
                  "Aware mode: the fitted trend only where the fit's rotation residual (RMS, rad) "
                  "is at most this, else the mean since the anchor (0: no limit)")
      ->capture_default_str();
  sub->add_option("--rs-aware-motion-trend-fit-target", flags->rs_aware_motion_trend_fit_target,
                  "Aware mode, with a fit window: the trend from the fitted acceleration (1), or "
                  "the two anchors' trend where the fit passes the residual gate (0)")
      ->capture_default_str();
  sub->add_option("--rs-aware-motion-huber-v", flags->rs_aware_motion_huber_v,
                  "Aware mode: Huber threshold of the motion prior on the translational velocity, "
                  "keyframe unit/s (0: quadratic)")
      ->capture_default_str();
  sub->add_option("--rs-aware-motion-huber-w", flags->rs_aware_motion_huber_w,
                  "Aware mode: the same on the angular velocity, rad/s")
      ->capture_default_str();
  sub->add_option("--rs-aware-free-velocity-level", flags->rs_aware_free_velocity_level,
                  "Aware mode: the pyramid levels coarser than this tie the velocity to the pose "
                  "(the motion prior's limit; -1: every level, 4: none)")
      ->capture_default_str();
  sub->add_option("--rs-aware-velocity-relative", flags->rs_aware_velocity_relative,
                  "Aware mode: 1 estimates the velocity relative to the motion prior's target "
                  "(better-scaled steps, the same cost), 0 the velocity itself")
      ->check(CLI::IsMember({0, 1}))
      ->capture_default_str();
  sub->add_option("--rs-aware-hessian-per-level", flags->rs_aware_hessian_per_level,
                  "Aware mode: 1 keeps each pyramid level's first normal-equation matrix for its "
                  "later steps (each step's gradient; cheaper evaluations), 0 forms it each step")
      ->check(CLI::IsMember({0, 1}))
      ->capture_default_str();
  sub->add_option("--rs-aware-rectify-depth", flags->rs_aware_rectify_depth,
                  "Aware mode: depth of the translation model when the tracked frame is "
                  "rectified for depth and keyframes: keyframe (per pixel) | plane (eq. 3.5)")
      ->capture_default_str();
  sub->add_flag("--affine", flags->affine, "Estimate affine brightness changes while tracking");
  sub->add_flag(
      "--no-loop-closure", flags->no_loop_closure,
      "No Sim(3) constraint search: odometry edges only, one pose-graph solve at the end");
  sub->add_option("--bootstrap-replay", flags->bootstrap_replay,
                  "Two-pass bootstrap: a probe runs up to this many first frames, and the run "
                  "starts from its converged depth carried back into the first frame (0: start "
                  "from the random depth, as LSD-SLAM)")
      ->capture_default_str();
}

void AddDatasetFlags(CLI::App* sub, DatasetFlags* flags, RunRequest* request) {
  sub->add_option("--readout", flags->readout_s,
                  "Readout time of the whole frame in seconds (overrides the calibration)");
  AddFrameSelectionFlags(sub, flags, request);
}

void AddFrameSelectionFlags(CLI::App* sub, DatasetFlags* flags, RunRequest* request) {
  sub->add_option("--start", flags->start, "First frame (listing position)")->capture_default_str();
  sub->add_option("--max-frames", flags->max_frames, "At most this many frames (-1: all)")
      ->capture_default_str();
  sub->add_flag("--allow-missing-tail", request->dataset_options.allow_missing_tail,
                "End the sequence at the first missing listed image when all later ones are "
                "missing too (a cut-down copy of a longer sequence)");
}

system::SystemOptions ToSystemOptions(const SystemFlags& flags, uint64_t seed) {
  system::SystemOptions options;
  options.seed = seed;
  options.rolling_shutter.mode = system::ParseRollingShutterMode(flags.rolling_shutter);
  options.rolling_shutter.motion = system::ParseRsMotionSource(flags.rs_motion);
  options.rolling_shutter.extra_iterations = flags.rs_iterations;
  options.rolling_shutter.extra_pass_coarsest_level = flags.rs_extra_coarsest_level;
  options.rolling_shutter.extra_pass_velocity_window_s = flags.rs_extra_window_s;
  options.rolling_shutter.delayed_depth_rectification = flags.rs_delayed_depth;
  options.rolling_shutter.translation_depth = system::ParseRsTranslationDepth(flags.rs_depth);
  if (flags.rs_relocalise != "rectified" && flags.rs_relocalise != "raw")
    throw InputError(
        "", 0, "--rs-relocalise: expected rectified or raw, found '" + flags.rs_relocalise + "'");
  options.rolling_shutter.rectify_relocalisation = flags.rs_relocalise == "rectified";
  if (flags.rs_interpolation == "bilinear") {
    options.rolling_shutter.rectifier.interpolation = rs::RectifyInterpolation::kBilinear;
  } else if (flags.rs_interpolation == "bicubic") {
    options.rolling_shutter.rectifier.interpolation = rs::RectifyInterpolation::kBicubic;
  } else {
    throw InputError(
        "", 0,
        "--rs-interpolation: expected bilinear or bicubic, found '" + flags.rs_interpolation + "'");
  }
  options.rolling_shutter.aware_prior_weight_v = flags.rs_aware_prior_v;
  options.rolling_shutter.aware_prior_weight_w = flags.rs_aware_prior_w;
  options.rolling_shutter.aware_depth = system::ParseRsAwareDepth(flags.rs_aware_depth);
  options.rolling_shutter.aware_next_velocity = flags.rs_aware_next_velocity;
  options.rolling_shutter.aware_next_velocity_max_dt_s = flags.rs_aware_next_velocity_max_dt;
  {
    const std::string& f = flags.rs_aware_next_velocity_for;
    if (f != "all" && f != "depth" && f != "keyframes")
      throw InputError("", 0, "--rs-aware-next-velocity-for: expected all, depth or keyframes");
    options.rolling_shutter.aware_next_velocity_depth = f != "keyframes";
    options.rolling_shutter.aware_next_velocity_keyframes = f != "depth";
  }
  options.rolling_shutter.aware_keyframe = system::ParseRsAwareKeyframe(flags.rs_aware_keyframe);
  options.rolling_shutter.raw_keyframe_velocity_max_dt_s = flags.rs_raw_keyframe_velocity_dt;
  options.rolling_shutter.aware_motion_prior_weight_v = flags.rs_aware_motion_prior_v;
  options.rolling_shutter.aware_motion_prior_weight_w = flags.rs_aware_motion_prior_w;
  options.rolling_shutter.aware_motion_window_s = flags.rs_aware_motion_window;
  options.rolling_shutter.aware_motion_trend = flags.rs_aware_motion_trend;
  options.rolling_shutter.aware_motion_trend_window_s = flags.rs_aware_motion_trend_window;
  options.rolling_shutter.aware_motion_trend_fit_window_s = flags.rs_aware_motion_trend_fit_window;
  options.rolling_shutter.aware_motion_trend_fit_max_rms_rad =
      flags.rs_aware_motion_trend_fit_max_rms;
  options.rolling_shutter.aware_motion_trend_fit_target = flags.rs_aware_motion_trend_fit_target;
  options.rolling_shutter.aware_motion_huber_v = flags.rs_aware_motion_huber_v;
  options.rolling_shutter.aware_motion_huber_w = flags.rs_aware_motion_huber_w;
  options.rolling_shutter.aware_free_velocity_coarsest_level = flags.rs_aware_free_velocity_level;
  options.rolling_shutter.aware_velocity_relative_to_target = flags.rs_aware_velocity_relative != 0;
  options.rolling_shutter.aware_hessian_per_level = flags.rs_aware_hessian_per_level != 0;
  if (flags.rs_aware_rectify_depth != "keyframe" && flags.rs_aware_rectify_depth != "plane")
    throw InputError("", 0,
                     "--rs-aware-rectify-depth: expected keyframe or plane, found '" +
                         flags.rs_aware_rectify_depth + "'");
  options.rolling_shutter.aware_translation_depth =
      system::ParseRsTranslationDepth(flags.rs_aware_rectify_depth);
  options.tracking.estimate_affine = flags.affine;
  options.loop.enabled = !flags.no_loop_closure;
  options.bootstrap_replay.frames = flags.bootstrap_replay;
  return options;
}

void ApplyDatasetFlags(const DatasetFlags& flags, RunRequest* request) {
  request->dataset_options.selection.start_index = flags.start;
  request->dataset_options.selection.max_frames = flags.max_frames;
  if (flags.readout_s >= 0.0) {
    request->readout_s = flags.readout_s;
  } else if (flags.readout_s != -1.0) {
    throw InputError("", 0, "--readout must be >= 0 seconds");
  }
}

}  // namespace rsslam::app
