// The project's own calibration YAML (written by WriteProjectCalibration and the simulator),
// parsed strictly: unknown keys, missing keys and wrong counts are errors.
//
//   # rsslam camera calibration
//   camera:
//     model: pinhole            # pinhole | radtan | fov | equidistant
//     width: 640
//     height: 480
//     intrinsics: [fx, fy, cx, cy]   # pixels; (0,0) is the centre of the first pixel
//     distortion: []            # radtan [k1,k2,p1,p2(,k3)]; fov [omega]; equidistant [k1,k2,k3,k4]
//   rolling_shutter:            # optional block; absent = global shutter
//     readout_time_s: 0.030     # whole-frame readout t_r
//     inter_frame_delay_s: 0.0033   # optional t_d; or frame_rate_hz: 30
//     row_order: top_to_bottom  # or bottom_to_top
//
// t_r, t_d and the frame rate f are related by 1/f = t_r + t_d (eq. 2.6): given f, t_d is
// 1/f − t_r; given t_d, f is 1/(t_r + t_d); given both, they must agree to 1 µs.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "rsslam/io/calibration_internal.h"
#include "rsslam/util/error.h"

namespace rsslam::calibration_internal {

namespace {

// The camera: block, strictly.
Calibration ParseCameraBlock(const YamlReader& y, const YAML::Node& root) {
  const YAML::Node cam = y.Get(root, "camera", y.Line(root));
  const int cam_line = y.KeyLine(root, "camera", y.Line(cam));
  if (!cam.IsMap()) y.Fail(cam_line, "expected camera: to be a mapping");
  y.OnlyKeys(cam, {"model", "width", "height", "intrinsics", "distortion"}, "camera");

  CameraModelSpec spec;
  const YAML::Node model_node = y.Get(cam, "model", cam_line);
  const std::string model = y.String(model_node, "model");
  const std::optional<CameraModelType> type = CameraModelTypeFromName(model);
  if (!type) {
    y.Fail(y.Line(model_node),
           "unknown model '" + model + "' (expected pinhole, radtan, fov or equidistant)");
  }
  spec.type = *type;
  const YAML::Node wn = y.Get(cam, "width", cam_line), hn = y.Get(cam, "height", cam_line);
  const long long w = y.Integer(wn, "width"), h = y.Integer(hn, "height");
  if (w < 1 || w > 100000) y.Fail(y.Line(wn), "expected width in [1, 100000] pixels");
  if (h < 1 || h > 100000) y.Fail(y.Line(hn), "expected height in [1, 100000] pixels");
  spec.width = static_cast<int>(w);
  spec.height = static_cast<int>(h);
  const YAML::Node intr = y.Get(cam, "intrinsics", cam_line);
  const std::vector<double> k = y.Numbers(intr, "intrinsics [fx, fy, cx, cy]", 4);
  spec.fx = k[0];
  spec.fy = k[1];
  spec.cx = k[2];
  spec.cy = k[3];
  const YAML::Node dist = y.Get(cam, "distortion", cam_line, /*allow_empty=*/true);
  spec.distortion = y.Numbers(dist, "distortion");
  const std::string problem = spec.Problem();
  if (!problem.empty()) {
    const bool in_dist = problem.find("distortion") != std::string::npos ||
                         problem.find("omega") != std::string::npos;
    y.Fail(in_dist ? y.Line(dist, y.Line(intr)) : y.Line(intr), "invalid camera: " + problem);
  }
  return Finish(y.path(), CalibrationFormat::kProject, spec, y.Line(intr));
}

// The optional inter_frame_delay_s and frame_rate_hz of the rolling_shutter: block rs (at
// rs_line), given t_r (at tr_node): each implies the other by eq. 2.6.
void ReadFrameTiming(const YamlReader& y, const YAML::Node& rs, int rs_line,
                     const YAML::Node& tr_node, double t_r, Calibration* c) {
  std::optional<double> t_d;
  if (y.Has(rs, "inter_frame_delay_s")) {
    const YAML::Node n = y.Get(rs, "inter_frame_delay_s", rs_line);
    t_d = y.Number(n, "inter_frame_delay_s");
    if (*t_d < 0.0) y.Fail(y.Line(n), "expected inter_frame_delay_s >= 0");
  }
  if (y.Has(rs, "frame_rate_hz")) {
    const YAML::Node n = y.Get(rs, "frame_rate_hz", rs_line);
    const double f = y.Number(n, "frame_rate_hz");
    if (!(f > 0.0 && f < 1e5)) y.Fail(y.Line(n), "expected frame_rate_hz in (0, 1e5)");
    if (t_r > 1.0 / f * (1.0 + 1e-9)) {
      y.Fail(y.Line(tr_node), "readout_time_s is longer than the frame interval 1/frame_rate_hz");
    }
    if (t_d && std::abs(t_r + *t_d - 1.0 / f) > 1e-6) {
      y.Fail(y.Line(n),
             "frame_rate_hz disagrees with readout_time_s + inter_frame_delay_s "
             "(1/f = t_r + t_d, eq. 2.6)");
    }
    c->frame_rate_hz = f;
    c->rolling_shutter.inter_frame_delay_s = t_d ? *t_d : std::max(0.0, 1.0 / f - t_r);
  } else if (t_d) {
    c->rolling_shutter.inter_frame_delay_s = *t_d;
    if (t_r + *t_d > 0.0) {
      // The rate this implies must be one frame_rate_hz: would accept, or the file written back
      // by WriteProjectCalibration (which states the rate) would not load (found by fuzzing).
      const double f = 1.0 / (t_r + *t_d);
      if (!(f < 1e5)) {
        y.Fail(y.Line(tr_node),
               "readout_time_s + inter_frame_delay_s must be at least 10 us (a frame rate below "
               "1e5 Hz)");
      }
      c->frame_rate_hz = f;
    }
  }
}

// The optional row_order of the rolling_shutter: block rs.
void ReadRowOrder(const YamlReader& y, const YAML::Node& rs, int rs_line, Calibration* c) {
  if (!y.Has(rs, "row_order")) return;
  const YAML::Node n = y.Get(rs, "row_order", rs_line);
  const std::string order = y.String(n, "row_order");
  if (order == "top_to_bottom") {
    c->rolling_shutter.row_order = RowOrder::kTopToBottom;
  } else if (order == "bottom_to_top") {
    c->rolling_shutter.row_order = RowOrder::kBottomToTop;
  } else {
    y.Fail(y.Line(n), "expected row_order top_to_bottom or bottom_to_top, found '" + order + "'");
  }
}

// The optional rolling_shutter: block, strictly; absent leaves c a global-shutter camera.
void ParseRollingShutterBlock(const YamlReader& y, const YAML::Node& root, Calibration* c) {
  if (!y.Has(root, "rolling_shutter")) return;
  const YAML::Node rs = y.Get(root, "rolling_shutter", y.Line(root));
  const int rs_line = y.KeyLine(root, "rolling_shutter", y.Line(rs));
  if (!rs.IsMap()) y.Fail(rs_line, "expected rolling_shutter: to be a mapping");
  y.OnlyKeys(rs, {"readout_time_s", "inter_frame_delay_s", "frame_rate_hz", "row_order"},
             "rolling_shutter");
  const YAML::Node tr_node = y.Get(rs, "readout_time_s", rs_line);
  const double t_r = y.Number(tr_node, "readout_time_s");
  if (t_r < 0.0) y.Fail(y.Line(tr_node), "expected readout_time_s >= 0");
  c->rolling_shutter.readout_s = t_r;
  ReadFrameTiming(y, rs, rs_line, tr_node, t_r, c);
  ReadRowOrder(y, rs, rs_line, c);
  const std::string rs_problem =
      c->rolling_shutter.Problem(c->frame_rate_hz ? 1.0 / *c->frame_rate_hz : 0.0);
  if (!rs_problem.empty()) y.Fail(y.Line(tr_node), "invalid rolling_shutter: " + rs_problem);
}

}  // namespace

Calibration ParseProjectYaml(const YamlReader& y, const YAML::Node& root) {
  y.OnlyKeys(root, {"camera", "rolling_shutter"}, "the calibration");
  Calibration c = ParseCameraBlock(y, root);
  ParseRollingShutterBlock(y, root, &c);
  return c;
}

namespace {

// Shortest decimal that reads back as exactly `v`, in exponent notation only for very small or
// very large magnitudes (500, not 5e+02).
std::string Num(double v) {
  const double a = std::abs(v);
  const bool exponent_ok = a != 0.0 && (a < 1e-4 || a >= 1e15);
  char buf[40];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof(buf), "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v &&
        (exponent_ok || std::string(buf).find('e') == std::string::npos))
      break;
  }
  return buf;
}

std::string List(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + "]";
}

}  // namespace
}  // namespace rsslam::calibration_internal

namespace rsslam {

void WriteProjectCalibration(const std::string& path, const Calibration& c) {
  using calibration_internal::List;
  using calibration_internal::Num;
  RSSLAM_CHECK(c.input != nullptr);
  const CameraModelSpec& s = c.input->spec();
  std::ofstream out(path);
  if (!out) throw InputError(path, 0, "cannot open file for writing");
  out << "# rsslam camera calibration\n"
      << "camera:\n"
      << "  model: " << CameraModelTypeName(s.type)
      << "            # pinhole | radtan | fov | equidistant\n"
      << "  width: " << s.width << "\n"
      << "  height: " << s.height << "\n"
      << "  intrinsics: " << List({s.fx, s.fy, s.cx, s.cy})
      << "   # pixels; (0,0) is the centre of the first pixel\n"
      << "  distortion: " << List(s.distortion)
      << "            # radtan [k1,k2,p1,p2(,k3)]; fov [omega]; equidistant [k1,k2,k3,k4]\n";
  const RollingShutterTiming& rs = c.rolling_shutter;
  if (!rs.is_global_shutter() || c.frame_rate_hz || rs.inter_frame_delay_s > 0.0 ||
      rs.row_order != RowOrder::kTopToBottom) {
    out << "rolling_shutter:            # optional block; absent = global shutter\n"
        << "  readout_time_s: " << Num(rs.readout_s) << "     # whole-frame readout t_r\n";
    if (c.frame_rate_hz) {
      out << "  frame_rate_hz: " << Num(*c.frame_rate_hz) << "   # 1/f = t_r + t_d\n";
    } else if (rs.inter_frame_delay_s > 0.0) {
      out << "  inter_frame_delay_s: " << Num(rs.inter_frame_delay_s) << "   # t_d\n";
    }
    out << "  row_order: "
        << (rs.row_order == RowOrder::kTopToBottom ? "top_to_bottom" : "bottom_to_top") << "  # or "
        << (rs.row_order == RowOrder::kTopToBottom ? "bottom_to_top" : "top_to_bottom") << "\n";
  }
  out.flush();
  if (!out) throw InputError(path, 0, "write error");
}

}  // namespace rsslam
