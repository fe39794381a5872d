// Kalibr camchain YAML (kalibr_calibrate_cameras / kalibr_calibrate_imu_camera output):
//   cam0:
//     camera_model: pinhole            (omni, ds, eucm are not supported)
//     intrinsics: [fu, fv, pu, pv]
//     distortion_model: radtan | equidistant | fov | none
//     distortion_coeffs: [...]
//     resolution: [width, height]
//     T_cam_imu: [[...], [...], [...], [...]]   (optional; T_body_cam = its inverse)
//     line_delay: 2.9e-05                        (optional, seconds per row) or
//     line_delay_nanoseconds: 29000              (optional, nanoseconds per row)
// The first camera (cam0, else the lowest camN) is read. The rolling-shutter readout of the
// whole frame is line_delay × height (DESIGN.md §4). Kalibr's pixel convention is OpenCV's.
#include <charconv>
#include <map>
#include <tuple>

#include "rsslam/io/calibration_internal.h"
#include "rsslam/util/error.h"

namespace rsslam::calibration_internal {

namespace {

// The first camera's key and node: cam0, else the lowest camN.
std::pair<std::string, YAML::Node> FirstCamera(const YamlReader& y, const YAML::Node& root) {
  std::map<int, YAML::Node> cams;
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (key.size() > 3 && key.compare(0, 3, "cam") == 0 &&
        key.find_first_not_of("0123456789", 3) == std::string::npos) {
      // An index beyond int is an error at its line, not an out_of_range escaping the reader.
      int index = 0;
      const char* first = key.data() + 3;
      const char* last = key.data() + key.size();
      const auto [end, ec] = std::from_chars(first, last, index);
      if (ec != std::errc() || end != last) {
        y.Fail(y.Line(kv.first), "camera key '" + key.substr(0, 24) + (key.size() > 24 ? "…" : "") +
                                     "': expected camN with N a camera index below 2^31");
      }
      cams[index] = kv.second;
    }
  }
  RSSLAM_CHECK(!cams.empty());
  return {"cam" + std::to_string(cams.begin()->first), cams.begin()->second};
}

// distortion_model and distortion_coeffs into spec; returns the line that a distortion
// problem is reported at.
int ReadDistortion(const YamlReader& y, const YAML::Node& cam, int cam_line,
                   CameraModelSpec* spec) {
  const YAML::Node dm_node = y.Get(cam, "distortion_model", cam_line);
  const std::string dm = y.String(dm_node, "distortion_model");
  if (dm == "radtan") {
    spec->type = CameraModelType::kRadTan;
  } else if (dm == "equidistant") {
    spec->type = CameraModelType::kEquidistant;
  } else if (dm == "fov") {
    spec->type = CameraModelType::kFov;
  } else if (dm == "none") {
    spec->type = CameraModelType::kPinhole;
  } else {
    y.Fail(y.Line(dm_node),
           "unknown distortion_model '" + dm + "' (expected radtan, equidistant, fov or none)");
  }
  int dist_line = y.Line(dm_node);
  if (y.Has(cam, "distortion_coeffs")) {
    const YAML::Node d = y.Get(cam, "distortion_coeffs", cam_line, /*allow_empty=*/true);
    spec->distortion = y.Numbers(d, "distortion_coeffs");
    dist_line = y.Line(d, dist_line);
  } else if (spec->type != CameraModelType::kPinhole) {
    y.Fail(cam_line, "missing key 'distortion_coeffs:'");
  }
  if (spec->type == CameraModelType::kFov && spec->distortion.size() == 1 &&
      spec->distortion[0] == 0.0) {
    spec->type = CameraModelType::kPinhole;
    spec->distortion.clear();
  }
  return dist_line;
}

// The optional line_delay (s) or line_delay_nanoseconds, per row: the frame's readout is it
// times the height.
void ReadLineDelay(const YamlReader& y, const YAML::Node& cam, int cam_line, int height,
                   Calibration* c) {
  const bool has_s = y.Has(cam, "line_delay"), has_ns = y.Has(cam, "line_delay_nanoseconds");
  if (has_s && has_ns)
    y.Fail(cam_line, "expected only one of line_delay and line_delay_nanoseconds");
  if (!has_s && !has_ns) return;
  const YAML::Node n = y.Get(cam, has_s ? "line_delay" : "line_delay_nanoseconds", cam_line);
  const double per_row =
      y.Number(n, has_s ? "line_delay" : "line_delay_nanoseconds") * (has_s ? 1.0 : 1e-9);
  c->rolling_shutter.readout_s = per_row * height;
  const std::string rs_problem = c->rolling_shutter.Problem();
  if (!rs_problem.empty()) y.Fail(y.Line(n), "invalid line delay: " + rs_problem);
}

// The optional T_cam_imu (4 rows of 4): T_body_cam is its inverse.
void ReadTCamImu(const YamlReader& y, const YAML::Node& cam, int cam_line, Calibration* c) {
  if (!y.Has(cam, "T_cam_imu")) return;
  const YAML::Node t = y.Get(cam, "T_cam_imu", cam_line);
  if (!t.IsSequence() || t.size() != 4) y.Fail(y.Line(t), "expected T_cam_imu as 4 rows of 4");
  std::vector<double> m;
  for (const auto& row : t) {
    const std::vector<double> r = y.Numbers(row, "T_cam_imu row", 4);
    m.insert(m.end(), r.begin(), r.end());
  }
  c->T_body_cam = RigidFromRowMajor(y, m, y.Line(t), "T_cam_imu").Inverse();
}

}  // namespace

Calibration ParseKalibrYaml(const YamlReader& y, const YAML::Node& root) {
  const auto [cam_name, cam] = FirstCamera(y, root);
  const int cam_line = y.KeyLine(root, cam_name, y.Line(cam));
  if (!cam.IsMap()) y.Fail(cam_line, "expected " + cam_name + " to be a mapping of camera keys");

  const YAML::Node model_node = y.Get(cam, "camera_model", cam_line);
  const std::string model = y.String(model_node, "camera_model");
  if (model != "pinhole") {
    y.Fail(y.Line(model_node), "unsupported camera_model '" + model + "' (supported: pinhole)");
  }
  const YAML::Node intr = y.Get(cam, "intrinsics", cam_line);
  const std::vector<double> k = y.Numbers(intr, "intrinsics [fu, fv, pu, pv]", 4);

  CameraModelSpec spec;
  spec.fx = k[0];
  spec.fy = k[1];
  spec.cx = k[2];
  spec.cy = k[3];
  std::tie(spec.width, spec.height) =
      y.Resolution(y.Get(cam, "resolution", cam_line), "resolution");
  const int dist_line = ReadDistortion(y, cam, cam_line, &spec);
  const std::string problem = spec.Problem();
  if (!problem.empty()) {
    y.Fail(problem.find("distortion") != std::string::npos ||
                   problem.find("omega") != std::string::npos
               ? dist_line
               : y.Line(intr),
           "invalid camera: " + problem);
  }
  Calibration c = Finish(y.path(), CalibrationFormat::kKalibr, spec, y.Line(intr));
  ReadLineDelay(y, cam, cam_line, spec.height, &c);
  ReadTCamImu(y, cam, cam_line, &c);
  return c;
}

}  // namespace rsslam::calibration_internal
