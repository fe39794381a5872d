// LSD-SLAM / DSO camera.txt.
//
//   line 1: the input camera, one of
//             fx fy cx cy k1 k2 p1 p2          (LSD-SLAM's OpenCV radial-tangential line)
//             fx fy cx cy omega                (FOV / ATAN; omega = 0 is a pinhole camera)
//             fx fy cx cy                      (pinhole)
//             Pinhole fx fy cx cy [0] | RadTan fx fy cx cy k1 k2 p1 p2 | FOV fx fy cx cy omega
//             | EquiDistant fx fy cx cy k1 k2 k3 k4 | KannalaBrandt fx fy cx cy k1 k2 k3 k4
//                                              (DSO's model prefixes, case-insensitive)
//   line 2: input width height
//   line 3: crop | full | none | fx fy cx cy 0  (the pinhole output; optional with line 4)
//   line 4: output width height
//
// Relative versus pixel values. When cx < 1 and cy < 1 the intrinsics are relative to the
// image size, as LSD-SLAM and DSO detect them (DSO does so for every model, LSD-SLAM for the FOV
// line; no real pixel calibration has its principal point inside the first pixel). Relative
// values describe the image as [0, 1]² with pixel i covering [i, i+1] / width, so the centre of
// pixel 0 is at 0.5 / width; the project puts pixel 0's centre at 0. The conversion is
// therefore, exactly as those tools apply it:
//     fx_px = fx · width,   cx_px = cx · width − 0.5   (and fy, cy with height).
// Pixel values are taken as they are (OpenCV's convention is already the project's). The same
// rule converts an explicit output line, relative to the output size of line 4.
// "none" keeps the input's K (rescaled to the output size) and removes only the distortion.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <tuple>

#include "rsslam/io/calibration_internal.h"
#include "rsslam/util/error.h"
#include "rsslam/util/text.h"

namespace rsslam::calibration_internal {
namespace {

bool LooksNumeric(const std::string& s) {
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end != s.c_str() && *end == '\0';
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::pair<int, int> ParseSize(const std::string& line, const std::string& path, int n,
                              const std::string& what) {
  const std::vector<std::string> f = SplitFields(line);
  if (f.size() != 2) {
    throw InputError(path, n,
                     "expected the " + what + " as 'width height', found " +
                         std::to_string(f.size()) + " fields");
  }
  const long long w = ParseInteger(f[0], path, n, what + " width");
  const long long h = ParseInteger(f[1], path, n, what + " height");
  if (w < 1 || h < 1 || w > 100000 || h > 100000) {
    throw InputError(
        path, n, "expected the " + what + " in [1, 100000] pixels, found " + f[0] + " x " + f[1]);
  }
  if (static_cast<double>(w) * h > 1e8) {
    throw InputError(path, n,
                     "expected the " + what + " below 1e8 pixels, found " + f[0] + " x " + f[1]);
  }
  return {static_cast<int>(w), static_cast<int>(h)};
}

// Converts relative intrinsics to pixels (see the file comment); pixel values pass through.
void ToPixels(double* fx, double* fy, double* cx, double* cy, int w, int h) {
  if (*cx < 1.0 && *cy < 1.0) {
    *fx *= w;
    *fy *= h;
    *cx = *cx * w - 0.5;
    *cy = *cy * h - 0.5;
  }
}

// The number of lines up to the last non-blank one; throws on an empty file or a blank line
// inside.
size_t ContentLines(const std::string& path, const std::vector<std::string>& lines) {
  size_t n = lines.size();
  while (n > 0 && Trim(lines[n - 1]).empty()) --n;
  if (n == 0) throw InputError(path, 0, "empty camera.txt");
  for (size_t i = 0; i < n; ++i) {
    if (Trim(lines[i]).empty()) {
      throw InputError(path, static_cast<int>(i) + 1,
                       "blank line inside camera.txt (expected at most 4 consecutive lines)");
    }
  }
  return n;
}

// The model of line 1 from its prefix (f[0], lower case; empty for a line of numbers) and its
// count of numbers v.
CameraModelType ModelType(const std::string& path, const std::vector<std::string>& f,
                          const std::string& prefix, const std::vector<double>& v) {
  const size_t count = v.size();
  auto require_count = [&](std::initializer_list<size_t> ok, const std::string& layout) {
    if (std::find(ok.begin(), ok.end(), count) == ok.end()) {
      throw InputError(
          path, 1,
          "expected '" + f[0] + " " + layout + "', found " + std::to_string(count) + " numbers");
    }
  };
  if (prefix.empty()) {
    if (count == 4) return CameraModelType::kPinhole;
    if (count == 5) return v[4] == 0.0 ? CameraModelType::kPinhole : CameraModelType::kFov;
    if (count == 8) return CameraModelType::kRadTan;
    throw InputError(path, 1,
                     "expected 4 (fx fy cx cy), 5 (fx fy cx cy omega) or 8 (fx fy cx cy k1 k2 "
                     "p1 p2) numbers or a model prefix, found " +
                         std::to_string(count));
  }
  if (prefix == "pinhole") {
    require_count({4, 5}, "fx fy cx cy [0]");
    if (count == 5 && v[4] != 0.0) {
      throw InputError(path, 1, "expected 0 as the 5th Pinhole value, found " + f[5]);
    }
    return CameraModelType::kPinhole;
  }
  if (prefix == "radtan") {
    require_count({8}, "fx fy cx cy k1 k2 p1 p2");
    return CameraModelType::kRadTan;
  }
  if (prefix == "fov") {
    require_count({5}, "fx fy cx cy omega");
    return v[4] == 0.0 ? CameraModelType::kPinhole : CameraModelType::kFov;
  }
  if (prefix == "equidistant" || prefix == "kannalabrandt") {
    require_count({8}, "fx fy cx cy k1 k2 k3 k4");
    return CameraModelType::kEquidistant;
  }
  throw InputError(path, 1,
                   "unknown camera model '" + f[0] +
                       "' (expected Pinhole, RadTan, FOV, EquiDistant, KannalaBrandt or a line "
                       "of numbers)");
}

// Line 1: the model, its intrinsics as written (relative or pixels) and its distortion.
CameraModelSpec ParseModelLine(const std::string& path, const std::string& line) {
  const std::vector<std::string> f = SplitFields(line);
  std::string prefix;
  size_t first = 0;
  if (!LooksNumeric(f[0])) {
    prefix = Lower(f[0]);
    first = 1;
  }
  std::vector<double> v;
  for (size_t i = first; i < f.size(); ++i) {
    v.push_back(
        ParseFiniteDouble(f[i], path, 1, "camera parameter " + std::to_string(v.size() + 1)));
  }
  CameraModelSpec spec;
  spec.type = ModelType(path, f, prefix, v);
  if (spec.type != CameraModelType::kPinhole) spec.distortion.assign(v.begin() + 4, v.end());
  spec.fx = v[0];
  spec.fy = v[1];
  spec.cx = v[2];
  spec.cy = v[3];
  return spec;
}

// Line 3's explicit output 'fx fy cx cy 0', relative to the output size (out's width, height).
void ParseExplicitOutput(const std::string& path, const std::vector<std::string>& f3,
                         UndistortOutput* out) {
  double o[5];
  for (int i = 0; i < 5; ++i) {
    o[i] = ParseFiniteDouble(f3[i], path, 3, "output parameter " + std::to_string(i + 1));
  }
  if (o[4] != 0.0) {
    throw InputError(path, 3,
                     "expected 0 as the 5th value of the output line (the output is "
                     "a pinhole camera), found " +
                         f3[4]);
  }
  ToPixels(&o[0], &o[1], &o[2], &o[3], out->width, out->height);
  out->mode = UndistortOutput::Mode::kExplicit;
  out->fx = o[0];
  out->fy = o[1];
  out->cx = o[2];
  out->cy = o[3];
  PinholeCamera k;
  k.width = out->width;
  k.height = out->height;
  k.fx = out->fx;
  k.fy = out->fy;
  k.cx = out->cx;
  k.cy = out->cy;
  if (!k.Problem().empty()) throw InputError(path, 3, "invalid output camera: " + k.Problem());
}

// Lines 3 and 4 (n lines in all, at least 3): the pinhole output.
UndistortOutput ParseOutputLines(const std::string& path, const std::vector<std::string>& lines,
                                 size_t n) {
  if (n < 4) {
    throw InputError(path, 4,
                     "file ends after line 3: expected the output size 'width height' on line 4");
  }
  if (n > 4) {
    throw InputError(path, 5, "unexpected line after the output size (camera.txt has 4 lines)");
  }
  UndistortOutput out;
  std::tie(out.width, out.height) = ParseSize(lines[3], path, 4, "output image size");
  const std::vector<std::string> f3 = SplitFields(lines[2]);
  const std::string mode = f3.size() == 1 ? Lower(f3[0]) : "";
  if (mode == "crop") {
    out.mode = UndistortOutput::Mode::kCrop;
  } else if (mode == "full") {
    out.mode = UndistortOutput::Mode::kFull;
  } else if (mode == "none") {
    out.mode = UndistortOutput::Mode::kKeepK;
  } else if (f3.size() == 5) {
    ParseExplicitOutput(path, f3, &out);
  } else {
    throw InputError(
        path, 3, "expected crop, full, none or 'fx fy cx cy 0', found '" + Trim(lines[2]) + "'");
  }
  return out;
}

}  // namespace

Calibration ParseCameraTxt(const std::string& path, const std::vector<std::string>& lines) {
  const size_t n = ContentLines(path, lines);
  CameraModelSpec spec = ParseModelLine(path, lines[0]);
  // Line 2: the input size.
  if (n < 2) {
    throw InputError(path, 2, "file ends after line 1: expected the input size 'width height'");
  }
  std::tie(spec.width, spec.height) = ParseSize(lines[1], path, 2, "input image size");
  ToPixels(&spec.fx, &spec.fy, &spec.cx, &spec.cy, spec.width, spec.height);
  Calibration c = Finish(path, CalibrationFormat::kCameraTxt, spec, 1);
  if (n < 3) return c;
  if (!c.SetOutput(ParseOutputLines(path, lines, n))) {
    throw InputError(path, 3,
                     "no usable pinhole output camera for this input camera and '" +
                         Trim(lines[2]) + "' (is the distortion plausible?)");
  }
  return c;
}

}  // namespace rsslam::calibration_internal
