// The flags that choose how the system runs, shared by `run`, `stability` and `demo` so the three
// turn the same flag into the same SystemOptions field.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "rsslam/system/options.h"
#include "run_pipeline.h"

namespace rsslam::app {

struct SystemFlags {
  std::string rolling_shutter = "off";  // off | rectify-rotation | rectify | aware
  std::string rs_motion = "velocity";   // velocity (measured better) | keyframe (the thesis)
  int rs_iterations = 1;                // extra rectify-and-track passes
  int rs_extra_coarsest_level =
      system::RollingShutterOptions().extra_pass_coarsest_level;  // -1: all
  double rs_extra_window_s = system::RollingShutterOptions().extra_pass_velocity_window_s;
  bool rs_delayed_depth = system::RollingShutterOptions().delayed_depth_rectification;
  std::string rs_depth = "plane";             // plane (eq. 3.5) | keyframe (per-pixel)
  std::string rs_interpolation = "bilinear";  // bilinear | bicubic (the rectifier's sampling)
  std::string rs_relocalise = "raw";  // raw | rectified: the lost frame relocalisation tracks
  // Aware mode's velocity prior (RollingShutterOptions::aware_prior_weight_*).
  double rs_aware_prior_v = system::RollingShutterOptions().aware_prior_weight_v;
  double rs_aware_prior_w = system::RollingShutterOptions().aware_prior_weight_w;
  // Aware mode's depth update: rectified | rows (RollingShutterOptions::aware_depth).
  std::string rs_aware_depth = system::ToString(system::RollingShutterOptions().aware_depth);
  bool rs_aware_next_velocity = system::RollingShutterOptions().aware_next_velocity;
  double rs_aware_next_velocity_max_dt =
      system::RollingShutterOptions().aware_next_velocity_max_dt_s;
  std::string rs_aware_next_velocity_for = "depth";
  // Aware mode's new keyframes: rectified | raw (RollingShutterOptions::aware_keyframe).
  std::string rs_aware_keyframe = system::ToString(system::RollingShutterOptions().aware_keyframe);
  // Raw keyframes' velocity from the next frame (RollingShutterOptions::
  // raw_keyframe_velocity_max_dt_s; 0: as tracked).
  double rs_raw_keyframe_velocity_dt =
      system::RollingShutterOptions().raw_keyframe_velocity_max_dt_s;
  // Its motion prior coupled to the pose (RollingShutterOptions::aware_motion_*).
  double rs_aware_motion_prior_v = system::RollingShutterOptions().aware_motion_prior_weight_v;
  double rs_aware_motion_prior_w = system::RollingShutterOptions().aware_motion_prior_weight_w;
  double rs_aware_motion_window = system::RollingShutterOptions().aware_motion_window_s;
  double rs_aware_motion_trend = system::RollingShutterOptions().aware_motion_trend;
  double rs_aware_motion_trend_window = system::RollingShutterOptions().aware_motion_trend_window_s;
  double rs_aware_motion_trend_fit_window =
      system::RollingShutterOptions().aware_motion_trend_fit_window_s;
  double rs_aware_motion_trend_fit_max_rms =
      system::RollingShutterOptions().aware_motion_trend_fit_max_rms_rad;
  bool rs_aware_motion_trend_fit_target =
      system::RollingShutterOptions().aware_motion_trend_fit_target;
  double rs_aware_motion_huber_v = system::RollingShutterOptions().aware_motion_huber_v;
  double rs_aware_motion_huber_w = system::RollingShutterOptions().aware_motion_huber_w;
  int rs_aware_free_velocity_level =
      system::RollingShutterOptions().aware_free_velocity_coarsest_level;
  int rs_aware_velocity_relative =
      system::RollingShutterOptions().aware_velocity_relative_to_target ? 1 : 0;
  int rs_aware_hessian_per_level = system::RollingShutterOptions().aware_hessian_per_level ? 1 : 0;
  std::string rs_aware_rectify_depth = "keyframe";  // keyframe | plane (aware_translation_depth)
  bool affine = false;                              // affine brightness in tracking
  bool no_loop_closure = false;  // odometry edges only, one pose-graph solve at the end
  // Probe frames of the two-pass bootstrap (BootstrapReplayOptions::frames; 0: off).
  int bootstrap_replay = system::BootstrapReplayOptions().frames;
};

// Flags that choose which frames of a dataset are read and how (all optional).
struct DatasetFlags {
  double readout_s = -1.0;  // -1: the calibration's readout time
  int64_t start = 0;        // first frame (listing position)
  int64_t max_frames = -1;  // -1: all
};

// --rolling-shutter, --rs-motion, --rs-iterations, --rs-depth, --rs-relocalise,
// --rs-aware-prior-v/-w, --affine, --no-loop-closure.
void AddSystemFlags(CLI::App* sub, SystemFlags* flags);
// --readout, --start, --max-frames, --allow-missing-tail (into `request`).
void AddDatasetFlags(CLI::App* sub, DatasetFlags* flags, RunRequest* request);
// The same without --readout (for commands that choose the readout themselves).
void AddFrameSelectionFlags(CLI::App* sub, DatasetFlags* flags, RunRequest* request);

// SystemOptions from the flags (camera and timing are filled later from the calibration by
// RunOnDataset). InputError on an unknown mode.
system::SystemOptions ToSystemOptions(const SystemFlags& flags, uint64_t seed);
// Copies the dataset flags into `request`; InputError on a bad --readout.
void ApplyDatasetFlags(const DatasetFlags& flags, RunRequest* request);

}  // namespace rsslam::app
