// The camera and readout a run uses, said once: the calibration (the user's file, the dataset's,
// or published intrinsics), the readout and where it came from (--readout, the calibration, or
// none), checked against the dataset's real frame interval (io/readout_check.h), and the
// warnings that go with them (never silenced by --quiet). The run's log starts with Describe;
// summary.json holds ToJson.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rsslam/io/calibration.h"
#include "rsslam/io/dataset.h"
#include "rsslam/io/readout_check.h"
#include "rsslam/system/options.h"
#include "run_config.h"

namespace rsslam::app {

struct RunCamera {
  Calibration calibration;
  std::string calibration_source;  // the file, or what the published intrinsics are
  ReadoutSource readout;
  double frame_interval_s = 0.0;      // the dataset's (median of its timestamps; 0: unknown)
  system::SystemOptions options;      // the config's, with the camera and the timing
  std::vector<std::string> warnings;  // full lines, "rsslam: warning: ..."
  std::vector<std::string> notes;     // full lines, "rsslam: note: ..."
};

// InputError when the readout is not shorter than the frame interval, blaming its source.
RunCamera ResolveRunCamera(const RunConfig& config, const Dataset& dataset);

// The log's first lines: the camera model and distortion, the undistorted output, the readout
// and its source, the frame interval and the rolling-shutter mode.
std::string Describe(const RunCamera& camera);

// summary.json's "camera" block.
nlohmann::json ToJson(const RunCamera& camera);

// A rolling-shutter mode with a readout time of zero (none in the calibration, no --readout)
// changes nothing: every row has the first row's pose. The one-line warning that says so and
// where a readout can come from, naming the calibration; empty when the mode is off or the
// readout is positive. Shared by run and demo so that both say the same.
std::string ZeroReadoutWarning(system::RollingShutterMode mode, double readout_s,
                               const std::string& calibration_source);

}  // namespace rsslam::app
