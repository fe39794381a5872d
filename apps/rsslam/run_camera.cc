#include "run_camera.h"

#include <cstdio>

#include "rsslam/io/dataset_calibration.h"

namespace rsslam::app {
namespace {

const char* OutputName(UndistortOutput::Mode mode) {
  switch (mode) {
    case UndistortOutput::Mode::kKeepK:
      return "keep K";
    case UndistortOutput::Mode::kCrop:
      return "crop";
    case UndistortOutput::Mode::kFull:
      return "full";
    case UndistortOutput::Mode::kExplicit:
      return "explicit";
  }
  return "?";
}

std::string Numbers(const std::vector<double>& v) {
  std::string s = "[";
  char n[32];
  for (size_t i = 0; i < v.size(); ++i) {
    std::snprintf(n, sizeof(n), "%s%.6g", i ? ", " : "", v[i]);
    s += n;
  }
  return s + "]";
}

// Where the readout comes from: --readout, else the calibration's, else none.
ReadoutSource Readout(const InputOptions& input, const RunCamera& c) {
  if (input.readout_s >= 0) return {input.readout_s, ReadoutOrigin::kFlag, "--readout"};
  if (c.calibration.rolling_shutter.readout_s > 0) {
    return {c.calibration.rolling_shutter.readout_s, ReadoutOrigin::kCalibration,
            c.calibration_source};
  }
  return {0.0, ReadoutOrigin::kNone, ""};
}

void AddWarnings(const RunConfig& config, RunCamera* c) {
  const system::RollingShutterMode mode = config.system.rolling_shutter.mode;
  const bool off = mode == system::RollingShutterMode::kOff;
  if (off && c->readout.origin == ReadoutOrigin::kFlag) {
    char s[64];
    std::snprintf(s, sizeof(s), "%g", c->readout.readout_s);
    c->warnings.push_back(std::string("rsslam: warning: --readout ") + s +
                          " has no effect with --rolling-shutter off (every row is taken as "
                          "exposed with the first); pass --rolling-shutter rectify or aware to "
                          "use it");
  }
  if (c->readout.origin == ReadoutOrigin::kNone) {
    const std::string w = ZeroReadoutWarning(mode, 0.0, c->calibration_source);
    if (!w.empty()) c->warnings.push_back(w);
  }
}

}  // namespace

std::string ZeroReadoutWarning(system::RollingShutterMode mode, double readout_s,
                               const std::string& calibration_source) {
  if (mode == system::RollingShutterMode::kOff || readout_s > 0.0) return "";
  return "rsslam: warning: " + calibration_source +
         ": no rolling-shutter readout time (t_r = 0), so --rolling-shutter " +
         system::ToString(mode) +
         " changes nothing; pass --readout SECONDS (e.g. 0.015-0.033 for a webcam), add a "
         "readout to the calibration (docs/calibration.md), or estimate it with rsslam "
         "calibrate-readout";
}

RunCamera ResolveRunCamera(const RunConfig& config, const Dataset& dataset) {
  RunCamera c;
  DatasetCalibration dc = ResolveDatasetCalibration(dataset, config.input.calibration);
  c.calibration = std::move(dc.calibration);
  c.calibration_source = dc.source;
  if (!dc.note.empty()) c.notes.push_back(dc.note);
  c.readout = Readout(config.input, c);
  c.frame_interval_s = dataset.frames->median_frame_interval_s();
  // Without timestamps to measure (one frame), the rate the calibration states.
  const double interval_s = c.frame_interval_s > 0 ? c.frame_interval_s
                            : c.calibration.frame_rate_hz && *c.calibration.frame_rate_hz > 0
                                ? 1.0 / *c.calibration.frame_rate_hz
                                : 0.0;
  CheckReadoutAgainstFrameInterval(c.readout, interval_s, dataset.root);
  c.options = config.system;
  c.options.camera = c.calibration.output;
  c.options.timing = c.calibration.rolling_shutter;
  c.options.timing.readout_s = c.readout.readout_s;
  AddWarnings(config, &c);
  return c;
}

std::string Describe(const RunCamera& c) {
  const CameraModelSpec& s = c.calibration.input->spec();
  const PinholeCamera& o = c.calibration.output;
  const bool published = c.calibration.format == CalibrationFormat::kPublished;
  char line[512];
  std::string text;
  std::snprintf(line, sizeof(line),
                "camera: %s %dx%d fx %.6g fy %.6g cx %.6g cy %.6g, distortion %s (%s%s%s)\n",
                CameraModelTypeName(s.type).c_str(), s.width, s.height, s.fx, s.fy, s.cx, s.cy,
                s.distortion.empty() ? "none" : Numbers(s.distortion).c_str(),
                c.calibration_source.c_str(), published ? "" : ", ",
                published ? "" : CalibrationFormatName(c.calibration.format).c_str());
  text += line;
  if (!c.calibration.undistortion_is_identity()) {
    std::snprintf(line, sizeof(line),
                  "        undistorted to pinhole %dx%d fx %.6g fy %.6g cx %.6g cy %.6g (%s)\n",
                  o.width, o.height, o.fx, o.fy, o.cx, o.cy,
                  OutputName(c.calibration.output_choice.mode));
    text += line;
  }
  std::snprintf(line, sizeof(line),
                "readout: %s%s; frame interval %.1f ms%s; --rolling-shutter %s\n",
                Describe(c.readout).c_str(),
                c.options.timing.row_order == RowOrder::kBottomToTop ? ", bottom row first" : "",
                1000 * c.frame_interval_s,
                c.frame_interval_s > 0 ? " (median of the timestamps)" : " (unknown)",
                system::ToString(c.options.rolling_shutter.mode));
  text += line;
  return text;
}

nlohmann::json ToJson(const RunCamera& c) {
  const CameraModelSpec& s = c.calibration.input->spec();
  const PinholeCamera& o = c.calibration.output;
  nlohmann::json j;
  j["calibration"] = c.calibration_source;
  j["format"] = CalibrationFormatName(c.calibration.format);
  j["model"] = CameraModelTypeName(s.type);
  j["width"] = s.width;
  j["height"] = s.height;
  j["intrinsics"] = {s.fx, s.fy, s.cx, s.cy};
  j["distortion"] = s.distortion;
  j["output"] = {{"mode", OutputName(c.calibration.output_choice.mode)},
                 {"width", o.width},
                 {"height", o.height},
                 {"intrinsics", {o.fx, o.fy, o.cx, o.cy}}};
  j["readout_s"] = c.readout.readout_s;
  j["readout_source"] = ToString(c.readout.origin);
  j["readout_from"] = c.readout.where;
  j["row_order"] =
      c.options.timing.row_order == RowOrder::kTopToBottom ? "top_to_bottom" : "bottom_to_top";
  j["frame_interval_s"] = c.frame_interval_s;
  return j;
}

}  // namespace rsslam::app
