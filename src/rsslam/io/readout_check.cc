#include "rsslam/io/readout_check.h"

#include <cstdio>

#include "rsslam/util/error.h"

namespace rsslam {
namespace {

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g s", s);
  return text;
}

std::string Milliseconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.1f ms", 1000.0 * s);
  return text;
}

}  // namespace

const char* ToString(ReadoutOrigin origin) {
  switch (origin) {
    case ReadoutOrigin::kNone:
      return "none";
    case ReadoutOrigin::kFlag:
      return "flag";
    case ReadoutOrigin::kCalibration:
      return "calibration";
    case ReadoutOrigin::kEstimate:
      return "estimate";
  }
  return "unknown";
}

std::string Describe(const ReadoutSource& source) {
  switch (source.origin) {
    case ReadoutOrigin::kNone:
      return "none (global shutter, t_r = 0)";
    case ReadoutOrigin::kFlag:
      return Seconds(source.readout_s) + " from " + source.where;
    case ReadoutOrigin::kCalibration:
      return Seconds(source.readout_s) + " from the calibration " + source.where;
    case ReadoutOrigin::kEstimate:
      return Seconds(source.readout_s) + " estimated by " + source.where;
  }
  return "";
}

void CheckReadoutAgainstFrameInterval(const ReadoutSource& source, double frame_interval_s,
                                      const std::string& dataset) {
  if (!(frame_interval_s > 0.0) || source.readout_s < frame_interval_s * (1.0 - 1e-9)) return;
  const std::string interval = "the frame interval of " + dataset + " (" +
                               Milliseconds(frame_interval_s) +
                               ", the median of its timestamps): a rolling shutter reads a frame "
                               "out within one frame interval (1/f = t_r + t_d)";
  const std::string value = Milliseconds(source.readout_s);
  switch (source.origin) {
    case ReadoutOrigin::kCalibration:
      throw InputError(
          source.where, 0,
          "the readout time " + value + " in this calibration is not shorter than " + interval);
    case ReadoutOrigin::kFlag:
      throw InputError("", 0,
                       source.where + " " + Seconds(source.readout_s) + " (" + value +
                           ") is not shorter than " + interval);
    case ReadoutOrigin::kEstimate:
    case ReadoutOrigin::kNone:
      throw InputError("", 0,
                       "the readout time " + value +
                           (source.where.empty() ? "" : " estimated by " + source.where) +
                           " is not shorter than " + interval);
  }
}

}  // namespace rsslam
