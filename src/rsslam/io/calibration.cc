#include "rsslam/io/calibration.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "rsslam/io/calibration_internal.h"
#include "rsslam/util/error.h"
#include "rsslam/util/text.h"

namespace rsslam {

std::string CalibrationFormatName(CalibrationFormat format) {
  switch (format) {
    case CalibrationFormat::kCameraTxt:
      return "camera.txt (LSD-SLAM / DSO)";
    case CalibrationFormat::kKalibr:
      return "Kalibr camchain YAML";
    case CalibrationFormat::kOpenCv:
      return "OpenCV calibration YAML";
    case CalibrationFormat::kEuroc:
      return "EuRoC / ASL sensor.yaml";
    case CalibrationFormat::kProject:
      return "rsslam calibration YAML";
    case CalibrationFormat::kPublished:
      return "published intrinsics";
  }
  return "unknown";
}

bool Calibration::undistortion_is_identity() const {
  if (!input || input->type() != CameraModelType::kPinhole) return false;
  const PinholeCamera k = input->pinhole();
  return k.width == output.width && k.height == output.height && k.fx == output.fx &&
         k.fy == output.fy && k.cx == output.cx && k.cy == output.cy;
}

bool Calibration::SetOutput(const UndistortOutput& choice) {
  RSSLAM_CHECK(input != nullptr);
  const std::optional<PinholeCamera> k = ComputeOutputCamera(*input, choice);
  if (!k) return false;
  output_choice = choice;
  output = *k;
  return true;
}

Undistorter Calibration::MakeUndistorter(const Undistorter::Options& options) const {
  RSSLAM_CHECK(input != nullptr);
  return Undistorter(input, output, options);
}

Calibration MakeCalibration(const CameraModelSpec& spec,
                            const RollingShutterTiming& rolling_shutter,
                            std::optional<double> frame_rate_hz) {
  Calibration c;
  c.input = MakeCameraModel(spec);
  // Keeping K always yields a valid camera for a valid spec.
  RSSLAM_CHECK(c.SetOutput(UndistortOutput()));
  c.rolling_shutter = rolling_shutter;
  c.frame_rate_hz = frame_rate_hz;
  return c;
}

namespace calibration_internal {

Calibration Finish(const std::string& path, CalibrationFormat format, const CameraModelSpec& spec,
                   int line) {
  const std::string problem = spec.Problem();
  if (!problem.empty()) throw InputError(path, line, "invalid camera: " + problem);
  // Problem() accepts any positive focal length. Below a pixel no lens and sensor make sense
  // (it is a relative value read as pixels, or a typo), and 1/fx would blow up every ray.
  if (spec.fx < 1.0 || spec.fy < 1.0) {
    std::ostringstream s;
    s << "invalid camera: focal lengths must be at least 1 pixel, found fx " << spec.fx << ", fy "
      << spec.fy;
    throw InputError(path, line, s.str());
  }
  Calibration c = MakeCalibration(spec);
  c.path = path;
  c.format = format;
  return c;
}

}  // namespace calibration_internal

namespace {

// The first line that is not blank, a comment or a YAML directive (0-based), or -1.
int FirstSignificantLine(const std::vector<std::string>& lines) {
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string t = Trim(lines[i]);
    if (t.empty() || t[0] == '#' || t[0] == '%') continue;
    return static_cast<int>(i);
  }
  return -1;
}

Calibration DispatchYaml(const calibration_internal::YamlReader& y, const YAML::Node& root);

Calibration ParseYaml(const std::string& path, std::vector<std::string> lines) {
  using calibration_internal::YamlReader;
  // OpenCV's FileStorage writes "%YAML:1.0", which is not a valid YAML directive; it becomes a
  // comment (keeping line numbers). Its "!!opencv-matrix" tags are plain YAML tags.
  if (!lines.empty() && lines[0].rfind("%YAML:", 0) == 0) lines[0] = "#" + lines[0];
  std::ostringstream text;
  for (const std::string& l : lines) text << l << '\n';
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.is_null() ? 0 : e.mark.line + 1,
                     "malformed YAML (" + e.msg + ")");
  }
  const YamlReader y(path);
  try {
    return DispatchYaml(y, root);
  } catch (const YAML::Exception& e) {
    // The parsers only use checked accessors; this is a last line of defence for odd documents.
    throw InputError(path, e.mark.is_null() ? 0 : e.mark.line + 1,
                     "unexpected YAML structure (" + e.msg + ")");
  }
}

Calibration DispatchYaml(const calibration_internal::YamlReader& y, const YAML::Node& root) {
  const std::string& path = y.path();
  if (!root.IsMap()) {
    throw InputError(path, y.Line(root), "expected a YAML mapping of calibration keys");
  }
  if (y.Has(root, "camera")) return calibration_internal::ParseProjectYaml(y, root);
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (key.size() > 3 && key.compare(0, 3, "cam") == 0 &&
        std::all_of(key.begin() + 3, key.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
      return calibration_internal::ParseKalibrYaml(y, root);
  }
  if (y.Has(root, "camera_matrix")) return calibration_internal::ParseOpenCvYaml(y, root);
  if (y.Has(root, "intrinsics") || y.Has(root, "sensor_type") || y.Has(root, "T_BS"))
    return calibration_internal::ParseEurocYaml(y, root);
  // A misspelled marker key would otherwise only say "unrecognised": name it.
  for (const auto& kv : root) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
    const std::string hint =
        DidYouMean(key, {"camera", "cam0", "camera_matrix", "intrinsics", "sensor_type", "T_BS"});
    if (!hint.empty()) {
      throw InputError(path, y.Line(kv.first),
                       "unrecognised calibration: unknown key '" + key + "'" + hint);
    }
  }
  throw InputError(path, y.Line(root),
                   "unrecognised calibration: expected a camera.txt, a Kalibr camchain (cam0:), "
                   "an OpenCV YAML (camera_matrix:), a EuRoC sensor.yaml (intrinsics:) or an "
                   "rsslam YAML (camera:)");
}

}  // namespace

Calibration LoadCalibration(const std::string& path) {
  const std::vector<std::string> lines = ReadLines(path);
  const int first = FirstSignificantLine(lines);
  if (first < 0) throw InputError(path, 0, "empty calibration file");
  const std::string& line = lines[first];
  // YAML mappings always have "key:" on their first line; camera.txt never contains ':'.
  if (Trim(line) == "---" || line.find(':') != std::string::npos) return ParseYaml(path, lines);
  return calibration_internal::ParseCameraTxt(path, lines);
}

}  // namespace rsslam
