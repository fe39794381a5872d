// Camera calibration files: what camera took the images, the pinhole camera the algorithms
// will see after undistortion, and the rolling-shutter timing.
//
// LoadCalibration auto-detects (a first significant line without ':' is camera.txt, else YAML)
// and parses, each in its own file calibration_<format>.cc which documents its conventions:
//   - LSD-SLAM / DSO camera.txt (first line: 8 OpenCV numbers, 5 FOV numbers, or a DSO model
//     prefix Pinhole / RadTan / FOV / EquiDistant / KannalaBrandt; line 2 input size; line 3
//     crop / full / none / "fx fy cx cy 0"; line 4 output size; an optional last line
//     "rolling_shutter t_r [row order]"),
//   - Kalibr camchain YAML (cam0: ..., line_delay, line_delay_s or line_delay_nanoseconds),
//   - OpenCV calibration YAML (camera_matrix / distortion_coefficients as !!opencv-matrix,
//     image_width / image_height; also ROS camera_info YAML; optional rolling_shutter:),
//   - EuRoC / ASL sensor.yaml (intrinsics, distortion_model, resolution, rate_hz, T_BS;
//     optional rolling_shutter:),
//   - the project's own YAML (camera: + optional rolling_shutter:; written by
//     WriteProjectCalibration and by the simulator).
// Every reader is strict: a key or keyword it does not know is an error naming the line, the
// expected keys and the nearest one ("did you mean"), never a value silently dropped. Every
// problem is an InputError "file:line: what was expected". Pixel coordinates follow the
// project convention everywhere: the centre of pixel (0, 0) is at (0, 0).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "rsslam/camera/camera_model.h"
#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/camera/undistorter.h"
#include "rsslam/geometry/se3.h"

namespace rsslam {

// kPublished: no file, a dataset's published intrinsics (io/dataset_calibration.h).
enum class CalibrationFormat { kCameraTxt, kKalibr, kOpenCv, kEuroc, kProject, kPublished };
std::string CalibrationFormatName(CalibrationFormat format);

struct Calibration {
  std::string path;  // the file it came from (empty when built in code)
  CalibrationFormat format = CalibrationFormat::kProject;

  std::shared_ptr<const CameraModel> input;  // the camera as calibrated (never null once loaded)
  // How the pinhole output was chosen. camera.txt says it (lines 3 and 4); every other format
  // keeps the input's K and size (kKeepK), which is the identity for a pinhole input.
  UndistortOutput output_choice;
  PinholeCamera output;  // the camera the algorithms see

  RollingShutterTiming rolling_shutter;  // readout 0 = global shutter
  std::optional<double> frame_rate_hz;
  std::optional<SE3> T_body_cam;  // EuRoC T_BS; Kalibr inverse(T_cam_imu) (body = IMU)

  bool undistortion_is_identity() const;
  // Re-chooses the pinhole output (e.g. from a command-line flag). False (and nothing changed)
  // when the choice gives no usable camera for this input (see ComputeOutputCamera).
  bool SetOutput(const UndistortOutput& choice);
  Undistorter MakeUndistorter(const Undistorter::Options& options = {}) const;
};

// Builds a Calibration from a model spec (spec.Problem() must be empty) with the kKeepK output.
Calibration MakeCalibration(const CameraModelSpec& spec,
                            const RollingShutterTiming& rolling_shutter = {},
                            std::optional<double> frame_rate_hz = std::nullopt);

Calibration LoadCalibration(const std::string& path);

// Writes the project's YAML format (camera: and, when the camera is rolling shutter or the
// frame rate is known, rolling_shutter:). The output choice and T_body_cam are not part of
// that format and are not written. Numbers are written so that they read back exactly.
void WriteProjectCalibration(const std::string& path, const Calibration& calibration);

}  // namespace rsslam
