// EuRoC / ASL sensor.yaml (also TUM RS-VI), camera sensors:
//   sensor_type: camera
//   T_BS: { cols: 4, rows: 4, data: [16 numbers, row-major] }   (body-from-sensor)
//   rate_hz: 20
//   resolution: [752, 480]
//   camera_model: pinhole
//   intrinsics: [fu, fv, cu, cv]
//   distortion_model: radial-tangential | equidistant   (radtan / fisheye / none accepted)
//   distortion_coefficients: [...]
//   comment: ...                                        (known, not used)
//   rolling_shutter:                                    (optional, this project's: the readout;
//     readout_time_s: 0.030                              see ParseRollingShutterBlock)
// Any other key (at the top or in T_BS) is an error naming it, never silently dropped.
// rate_hz is the frame rate a rolling_shutter block's readout is checked against.
// T_BS becomes T_body_cam (it maps camera points into the body frame, which the ground truth
// of these datasets is given in). The pixel convention is OpenCV's.
#include <tuple>

#include "rsslam/io/calibration_internal.h"
#include "rsslam/util/error.h"

namespace rsslam::calibration_internal {

namespace {

// T_BS: { rows: 4, cols: 4, data: [16 numbers] }, the body-from-sensor transform.
SE3 ReadTbs(const YamlReader& y, const YAML::Node& root, int root_line) {
  const YAML::Node t = y.Get(root, "T_BS", root_line);
  const int t_line = y.KeyLine(root, "T_BS", y.Line(t));
  if (!t.IsMap()) y.Fail(t_line, "expected T_BS as { rows: 4, cols: 4, data: [16 numbers] }");
  y.OnlyKeys(t, {"rows", "cols", "data"}, "T_BS");
  const std::vector<double> m = y.Numbers(y.Get(t, "data", t_line), "T_BS data", 16);
  for (const char* dim : {"rows", "cols"}) {
    if (y.Has(t, dim) && y.Integer(y.Get(t, dim, t_line), std::string("T_BS ") + dim) != 4) {
      y.Fail(t_line, std::string("expected T_BS ") + dim + ": 4");
    }
  }
  return RigidFromRowMajor(y, m, t_line, "T_BS");
}

}  // namespace

Calibration ParseEurocYaml(const YamlReader& y, const YAML::Node& root) {
  const int root_line = y.Line(root);
  y.OnlyKeys(root,
             {"sensor_type", "comment", "T_BS", "rate_hz", "resolution", "camera_model",
              "intrinsics", "distortion_model", "distortion_coefficients", "rolling_shutter"},
             "a EuRoC sensor.yaml");
  if (y.Has(root, "sensor_type")) {
    const YAML::Node t = y.Get(root, "sensor_type", root_line);
    const std::string type = y.String(t, "sensor_type");
    if (type != "camera") y.Fail(y.Line(t), "expected sensor_type: camera, found '" + type + "'");
  }
  if (y.Has(root, "camera_model")) {
    const YAML::Node m = y.Get(root, "camera_model", root_line);
    const std::string model = y.String(m, "camera_model");
    if (model != "pinhole") {
      y.Fail(y.Line(m), "unsupported camera_model '" + model + "' (supported: pinhole)");
    }
  }
  CameraModelSpec spec;
  const YAML::Node intr = y.Get(root, "intrinsics", root_line);
  const std::vector<double> k = y.Numbers(intr, "intrinsics [fu, fv, cu, cv]", 4);
  spec.fx = k[0];
  spec.fy = k[1];
  spec.cx = k[2];
  spec.cy = k[3];
  std::tie(spec.width, spec.height) =
      y.Resolution(y.Get(root, "resolution", root_line), "resolution");

  const YAML::Node dm_node = y.Get(root, "distortion_model", root_line);
  const std::string dm = y.String(dm_node, "distortion_model");
  if (dm == "radial-tangential" || dm == "radtan" || dm == "plumb_bob") {
    spec.type = CameraModelType::kRadTan;
  } else if (dm == "equidistant" || dm == "fisheye") {
    spec.type = CameraModelType::kEquidistant;
  } else if (dm == "none") {
    spec.type = CameraModelType::kPinhole;
  } else {
    y.Fail(y.Line(dm_node), UnknownWord("distortion_model", dm,
                                        {"radial-tangential", "radtan", "plumb_bob", "equidistant",
                                         "fisheye", "none"}));
  }
  int d_line = y.Line(dm_node);
  if (spec.type != CameraModelType::kPinhole || y.Has(root, "distortion_coefficients")) {
    const YAML::Node d = y.Get(root, "distortion_coefficients", root_line, /*allow_empty=*/true);
    spec.distortion = y.Numbers(d, "distortion_coefficients");
    d_line = y.Line(d, d_line);
  }
  const std::string problem = spec.Problem();
  if (!problem.empty()) {
    y.Fail(problem.find("distortion") != std::string::npos ? d_line : y.Line(intr),
           "invalid camera: " + problem);
  }
  Calibration c = Finish(y.path(), CalibrationFormat::kEuroc, spec, y.Line(intr));

  if (y.Has(root, "rate_hz")) {
    const YAML::Node r = y.Get(root, "rate_hz", root_line);
    const double hz = y.Number(r, "rate_hz");
    if (!(hz > 0.0 && hz < 1e5)) y.Fail(y.Line(r), "expected rate_hz in (0, 1e5)");
    c.frame_rate_hz = hz;
    c.rolling_shutter.inter_frame_delay_s = 1.0 / hz;  // global shutter: t_r = 0 (eq. 2.6)
  }
  if (y.Has(root, "T_BS")) c.T_body_cam = ReadTbs(y, root, root_line);
  ParseRollingShutterBlock(y, root, &c);
  return c;
}

}  // namespace rsslam::calibration_internal
