// Running the system over a dataset: shared by `run`, `stability`, `demo`, `calibrate-readout`
// and `lab`. Opens the dataset and its calibration, undistorts, feeds every frame, writes the
// run's files as it goes (run_outputs.h).
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rsslam/io/calibration.h"
#include "rsslam/io/dataset.h"
#include "rsslam/system/experiment_hooks.h"
#include "rsslam/system/system.h"
#include "run_config.h"

namespace rsslam::app {

struct RunRequest {
  RunConfig config;     // the input and the system's options (camera, timing: the calibration's)
  std::string out_dir;  // where the run's files go
  bool quiet = false;   // no progress output (warnings are always printed)
  // Called with every frame's result besides the run's file writer (not owned; must outlive
  // the run).
  std::vector<system::Observer*> observers;
  // Experiments (`rsslam lab`): hooks made for the run's final options.
  std::function<std::unique_ptr<system::ExperimentHooks>(const system::SystemOptions&)> make_hooks;
  // Experiments: called with the hooks after the run, before the outputs are complete.
  std::function<void(system::ExperimentHooks*)> after_run;
};

struct RunOutcome {
  system::SystemStats stats;
  bool interrupted = false;
  double wall_s = 0.0;
  double frames_per_s = 0.0;
  int64_t unreadable_frames = 0;  // skipped (InputOptions::on_bad_frame)
  std::string error;  // a read error that ended the run early (outputs still written)
};

// The dataset options of an input.
DatasetOptions ToDatasetOptions(const InputOptions& input);

// Calibration of an input: its calibration file, else the dataset's own (InputError if none).
Calibration LoadRunCalibration(const InputOptions& input, const Dataset& dataset);

// Runs. `stop` is polled between frames (Ctrl-C): the current frame finishes, outputs are
// written and `interrupted` is set.
RunOutcome RunOnDataset(const RunRequest& request, const std::atomic<bool>* stop);

}  // namespace rsslam::app
