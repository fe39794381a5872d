// Running the system over a dataset: shared by `run`, `stability` and `demo`. Opens the dataset
// and its calibration, undistorts, feeds every frame, writes the run's files as it goes.
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rsslam/io/calibration.h"
#include "rsslam/io/dataset.h"
#include "rsslam/system/options.h"
#include "rsslam/system/system.h"

namespace rsslam::app {

struct RunRequest {
  std::string dataset;      // path (any layout OpenDataset knows)
  std::string calibration;  // empty: the one the dataset carries
  std::string out_dir;      // where the run's files go
  DatasetOptions dataset_options;
  std::optional<double> readout_s;  // overrides the calibration's rolling-shutter readout
  // Experiments: rectify with this trajectory's motion (TUM file, camera-to-world, e.g. the
  // simulator's groundtruth_dense.txt) instead of the system's prediction; the translation
  // model's plane depth is then `known_motion_plane_depth` in that trajectory's units.
  std::string known_motion;
  double known_motion_plane_depth = 2.0;
  bool known_motion_every_row = false;  // each row's pose from the trajectory, not two ends
  // Experiments, with known_motion: the translation model's depth from this simulator dataset
  // folder's depth/ (16-bit PNG, 5000 = 1 m, indexed as its times.txt; the global-shutter
  // sequence's depth is the depth in the camera at each frame's first-row time).
  std::string known_depth;
  // Experiments (system/oracle.h): ground truth from the simulator dataset folder
  // `oracle_truth` (with gs/ and rs/, written with `simulate --write-depth`) in one place of the
  // loop: new keyframes' depth (and after every depth update), their image (the global-shutter
  // one), their rectification (the true motion), the aware tracker's velocity.
  std::string oracle_truth;
  bool oracle_keyframe_depth = false;
  bool oracle_depth_after_updates = false;
  double oracle_depth_until_s = 1e300;
  bool oracle_keyframe_image = false;
  bool oracle_keyframe_motion = false;
  bool oracle_velocity = false;
  bool quiet = false;
  // Called with every frame's result besides the run's file writer (not owned; must outlive
  // the run).
  std::vector<system::Observer*> observers;
};

struct RunOutcome {
  system::SystemStats stats;
  bool interrupted = false;
  double wall_s = 0.0;
  double frames_per_s = 0.0;
  std::string error;  // a read error that ended the run early (outputs still written)
};

// Calibration of a request: --calib, else the dataset's own file (InputError if none).
Calibration LoadRunCalibration(const RunRequest& request, const Dataset& dataset);

// A rolling-shutter mode with a readout time of zero (the calibration has no rolling_shutter
// block and --readout was not given) changes nothing: every row has the first row's pose. The
// one-line warning that says so and how to set it, naming the calibration file; empty when the
// mode is off or the readout is positive.
std::string ZeroReadoutWarning(system::RollingShutterMode mode, double readout_s,
                               const std::string& calibration_path);

// Runs; `options` gets the camera and timing from the calibration. `stop` is polled between
// frames (Ctrl-C): the current frame finishes, outputs are written and `interrupted` is set.
RunOutcome RunOnDataset(const RunRequest& request, system::SystemOptions options,
                        const std::atomic<bool>* stop);

}  // namespace rsslam::app
