// OpenCV calibration YAML, as cv::FileStorage writes it after cv::calibrateCamera (and the ROS
// camera_info YAML, which has the same keys with plain mappings):
//   %YAML:1.0
//   image_width: 640
//   image_height: 480
//   camera_matrix: !!opencv-matrix
//     { rows: 3, cols: 3, dt: d, data: [fx, 0, cx, 0, fy, cy, 0, 0, 1] }
//   distortion_coefficients: !!opencv-matrix
//     { rows: 1, cols: 5, dt: d, data: [k1, k2, p1, p2, k3] }
//   distortion_model: plumb_bob   (optional: plumb_bob / radtan / radial-tangential,
//                                  equidistant / fisheye, rational_polynomial)
//   fisheye_model: 1              (optional, OpenCV's calibration sample: equidistant)
//   rolling_shutter:              (optional, this project's: the readout; see
//     readout_time_s: 0.030        ParseRollingShutterBlock in calibration_internal.h)
// 0 coefficients is a pinhole camera; 4 or 5 radial-tangential; 8, 12 or 14 (OpenCV's rational
// and thin-prism models) only when every term beyond k3 is zero. A skewed camera matrix is
// rejected. OpenCV's pixel convention is the project's. The other keys OpenCV's calibration
// samples and ROS write (calibration_time, flags, avg_reprojection_error, rectification_matrix,
// ...) are known and not used; any other key is an error naming it, never silently dropped.
#include <cmath>

#include "rsslam/io/calibration_internal.h"
#include "rsslam/util/error.h"

namespace rsslam::calibration_internal {
namespace {

const std::vector<std::string> kTopKeys = {
    // read
    "image_width", "image_height", "camera_matrix", "distortion_coefficients", "distortion_model",
    "fisheye_model", "rolling_shutter",
    // written by OpenCV's calibration samples and ROS camera_info, not used
    "calibration_time", "nframes", "nr_of_frames", "board_width", "board_height", "square_size",
    "aspectRatio", "fix_aspect_ratio", "flags", "avg_reprojection_error",
    "per_view_reprojection_errors", "extrinsic_parameters", "image_points", "grid_points",
    "camera_name", "rectification_matrix", "projection_matrix"};

// The data of an !!opencv-matrix / camera_info matrix (a mapping with data:, checked against
// rows: and cols: when given) or a plain list.
std::vector<double> MatrixData(const YamlReader& y, const YAML::Node& node,
                               const std::string& what) {
  if (node.IsSequence()) return y.Numbers(node, what);
  if (!node.IsMap()) y.Fail(y.Line(node), "expected " + what + " as a matrix with data: [...]");
  y.OnlyKeys(node, {"rows", "cols", "dt", "data"}, what);
  const std::vector<double> data = y.Numbers(y.Get(node, "data", y.Line(node)), what + " data");
  if (y.Has(node, "rows") && y.Has(node, "cols")) {
    const long long rows = y.Integer(y.Get(node, "rows", y.Line(node)), what + " rows");
    const long long cols = y.Integer(y.Get(node, "cols", y.Line(node)), what + " cols");
    if (rows < 0 || cols < 0 || rows * cols != static_cast<long long>(data.size())) {
      y.Fail(y.Line(node), what + ": rows × cols does not match the number of data values");
    }
  }
  return data;
}

// The distortion model and coefficients into `spec` (type and distortion); returns the line
// problems with the coefficients are reported at.
int ReadDistortion(const YamlReader& y, const YAML::Node& root, int root_line,
                   CameraModelSpec* spec) {
  // OpenCV's calibration sample says "fisheye_model: 1" instead of naming the model.
  bool fisheye_flag = false;
  if (y.Has(root, "fisheye_model")) {
    const YAML::Node f = y.Get(root, "fisheye_model", root_line);
    fisheye_flag = y.Integer(f, "fisheye_model") != 0;
  }
  std::string model = fisheye_flag ? "fisheye" : "plumb_bob";
  int model_line = root_line;
  if (y.Has(root, "distortion_model")) {
    const YAML::Node m = y.Get(root, "distortion_model", root_line);
    model = y.String(m, "distortion_model");
    model_line = y.KeyLine(root, "distortion_model", y.Line(m));
    if (fisheye_flag && model != "fisheye" && model != "equidistant") {
      y.Fail(model_line, "distortion_model '" + model + "' contradicts fisheye_model: 1");
    }
  }
  std::vector<double> d;
  int d_line = root_line;
  if (y.Has(root, "distortion_coefficients")) {
    const YAML::Node dn = y.Get(root, "distortion_coefficients", root_line);
    d = MatrixData(y, dn, "distortion_coefficients");
    d_line = y.KeyLine(root, "distortion_coefficients", y.Line(dn));
  }
  if (model == "plumb_bob" || model == "radtan" || model == "radial-tangential" ||
      model == "rational_polynomial") {
    if (d.size() == 8 || d.size() == 12 || d.size() == 14) {
      for (size_t i = 5; i < d.size(); ++i) {
        if (d[i] != 0.0) {
          y.Fail(d_line, "only k1 k2 p1 p2 k3 are supported; coefficient " + std::to_string(i + 1) +
                             " (rational / thin-prism model) is not zero");
        }
      }
      d.resize(5);
    }
    if (d.empty()) {
      spec->type = CameraModelType::kPinhole;
    } else if (d.size() == 4 || d.size() == 5) {
      spec->type = CameraModelType::kRadTan;
    } else {
      y.Fail(d_line, "expected 0, 4, 5, 8, 12 or 14 distortion_coefficients, found " +
                         std::to_string(d.size()));
    }
  } else if (model == "equidistant" || model == "fisheye") {
    spec->type = CameraModelType::kEquidistant;
  } else {
    y.Fail(model_line, UnknownWord("distortion_model", model,
                                   {"plumb_bob", "radtan", "radial-tangential",
                                    "rational_polynomial", "equidistant", "fisheye"}));
  }
  spec->distortion = d;
  return d_line;
}

}  // namespace

Calibration ParseOpenCvYaml(const YamlReader& y, const YAML::Node& root) {
  const int root_line = y.Line(root);
  y.OnlyKeys(root, kTopKeys, "an OpenCV calibration");
  CameraModelSpec spec;
  const long long w = y.Integer(y.Get(root, "image_width", root_line), "image_width");
  const long long h = y.Integer(y.Get(root, "image_height", root_line), "image_height");
  if (w < 1 || h < 1 || w > 100000 || h > 100000) {
    y.Fail(y.Line(y.Get(root, "image_width", root_line)),
           "expected image_width and image_height in [1, 100000] pixels");
  }
  spec.width = static_cast<int>(w);
  spec.height = static_cast<int>(h);

  const YAML::Node km = y.Get(root, "camera_matrix", root_line);
  const std::vector<double> k = MatrixData(y, km, "camera_matrix");
  const int k_line = y.KeyLine(root, "camera_matrix", y.Line(km));
  if (k.size() != 9) y.Fail(k_line, "expected 9 values (3 × 3) in camera_matrix");
  if (k[1] != 0.0) y.Fail(k_line, "camera_matrix has skew (K[0][1] != 0), which is not supported");
  if (k[3] != 0.0 || k[6] != 0.0 || k[7] != 0.0 || k[8] != 1.0) {
    y.Fail(k_line, "expected camera_matrix [fx 0 cx; 0 fy cy; 0 0 1]");
  }
  spec.fx = k[0];
  spec.cx = k[2];
  spec.fy = k[4];
  spec.cy = k[5];

  const int d_line = ReadDistortion(y, root, root_line, &spec);
  const std::string problem = spec.Problem();
  if (!problem.empty()) {
    y.Fail(problem.find("distortion") != std::string::npos ? d_line : k_line,
           "invalid camera: " + problem);
  }
  Calibration c = Finish(y.path(), CalibrationFormat::kOpenCv, spec, k_line);
  ParseRollingShutterBlock(y, root, &c);
  return c;
}

}  // namespace rsslam::calibration_internal
