// One readout story: wherever a run's rolling-shutter readout time comes from (a flag, the
// calibration file, an estimate), it is checked against the dataset's real frame interval, the
// median of its timestamps, and an impossible value is blamed on where it came from. A rolling
// shutter reads a frame out within one frame interval (1/f = t_r + t_d, eq. 2.6).
#pragma once

#include <string>

namespace rsslam {

enum class ReadoutOrigin {
  kNone,         // no readout anywhere: 0 (global shutter)
  kFlag,         // a command-line flag (`where` names it, e.g. "--readout")
  kCalibration,  // the calibration (`where` is its file, or what the calibration was)
  kEstimate,     // an estimate (`where` names the estimate, e.g. calibrate-readout's output)
};

struct ReadoutSource {
  double readout_s = 0.0;
  ReadoutOrigin origin = ReadoutOrigin::kNone;
  std::string where;
};

// "0.030 s from --readout", "0.030 s from the calibration FILE", "none (global shutter)".
std::string Describe(const ReadoutSource& source);
// "flag", "calibration", "estimate", "none" (for summary.json).
const char* ToString(ReadoutOrigin origin);

// InputError when source.readout_s ≥ frame_interval_s (> 0; 0 = unknown: no check), naming the
// source as the file (a calibration) or in the message (a flag, an estimate), the interval and
// the dataset it was measured on.
void CheckReadoutAgainstFrameInterval(const ReadoutSource& source, double frame_interval_s,
                                      const std::string& dataset);

}  // namespace rsslam
