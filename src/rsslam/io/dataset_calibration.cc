#include "rsslam/io/dataset_calibration.h"

#include <cstdio>

#include "rsslam/util/error.h"

namespace rsslam {
namespace {

// The colour cameras' intrinsics from the TUM RGB-D benchmark's file-format page (Sturm et al.
// 2012): freiburg1 and freiburg2 images are distorted (OpenCV k1 k2 p1 p2 k3); freiburg3 images
// were undistorted by TUM, so its model is a pinhole.
struct TumCamera {
  double fx, fy, cx, cy;
  double k1, k2, p1, p2, k3;
};
constexpr TumCamera kTumCameras[3] = {{517.306408, 516.469215, 318.643040, 255.313989, 0.262383,
                                       -0.953104, -0.005358, 0.002628, 1.163314},
                                      {520.908620, 521.007327, 325.141442, 249.701764, 0.231222,
                                       -0.784899, -0.003257, -0.000105, 0.917205},
                                      {535.4, 539.2, 320.1, 247.6, 0, 0, 0, 0, 0}};

std::string TumValues() {
  return "TUM's published intrinsics are fr1 fx 517.3 fy 516.5 cx 318.6 cy 255.3 with distortion, "
         "fr2 520.9 521.0 325.1 249.7 with distortion, fr3 535.4 539.2 320.1 247.6 without; "
         "a folder named after its camera (e.g. rgbd_dataset_freiburg3_teddy) gets them";
}

std::string Searched(const Dataset& d) {
  std::string list;
  for (const std::string& s : d.calibration_searched) list += (list.empty() ? "" : ", ") + s;
  return list.empty() ? "nothing" : list;
}

}  // namespace

Calibration TumRgbdCalibration(int freiburg) {
  RSSLAM_CHECK(freiburg >= 1 && freiburg <= 3);
  const TumCamera& t = kTumCameras[freiburg - 1];
  CameraModelSpec spec;
  spec.width = 640;
  spec.height = 480;
  spec.fx = t.fx;
  spec.fy = t.fy;
  spec.cx = t.cx;
  spec.cy = t.cy;
  if (freiburg == 3) {
    spec.type = CameraModelType::kPinhole;
  } else {
    spec.type = CameraModelType::kRadTan;
    spec.distortion = {t.k1, t.k2, t.p1, t.p2, t.k3};
  }
  Calibration c = MakeCalibration(spec);
  c.format = CalibrationFormat::kPublished;
  return c;
}

DatasetCalibration ResolveDatasetCalibration(const Dataset& dataset,
                                             const std::string& explicit_path) {
  DatasetCalibration out;
  if (!explicit_path.empty() || !dataset.calibration_path.empty()) {
    const std::string& path = explicit_path.empty() ? dataset.calibration_path : explicit_path;
    out.calibration = LoadCalibration(path);
    out.source = path;
    return out;
  }
  if (dataset.calibration_kind == CalibrationKind::kTumRgbdPublished) {
    const int n = dataset.tum_rgbd_freiburg;
    out.calibration = TumRgbdCalibration(n);
    out.source = "TUM RGB-D freiburg" + std::to_string(n) + " published intrinsics";
    const CameraModelSpec& s = out.calibration.input->spec();
    char values[160];
    std::snprintf(values, sizeof(values), "fx %g fy %g cx %g cy %g, %s", s.fx, s.fy, s.cx, s.cy,
                  n == 3 ? "no distortion" : "radial-tangential distortion");
    out.note = "rsslam: note: " + dataset.root + " has no calibration file; its name says TUM " +
               "RGB-D freiburg" + std::to_string(n) + ", so TUM's published intrinsics are used (" +
               values + "; pass --calib FILE to use another)";
    return out;
  }
  std::string what = "no calibration file found (looked for " + Searched(dataset) + ")";
  if (dataset.tum_rgbd_freiburg == 0) {
    what += "; this is a TUM RGB-D folder whose name does not say its camera: pass --calib FILE. " +
            TumValues();
  } else {
    what += "; pass one with --calib FILE";
  }
  throw InputError(dataset.root, 0, what);
}

}  // namespace rsslam
