// Opening a dataset: detects the layout of a folder (or a video file), returns a FrameSource over
// its images and says where its calibration and ground-truth files are (as paths: parsing them is
// the job of io/calibration and io/trajectory_io).
//
// Layouts, tried in this order on a folder `root`:
//   kAsl         EuRoC / TUM RS-VI: root/mav0/camN/{data.csv,data/} (root may also be mav0/ or
//                camN/ itself). data.csv "#timestamp [ns],filename", ns stamps -> seconds.
//   kTumRgbd     root/rgb.txt "timestamp filename" ('#' comments), paths relative to root.
//                With depth.txt beside it and no calibration file, the folder name may say the
//                camera (TumRgbdFreiburgFromName), whose published intrinsics are then used.
//   kTumMonoVO   root/times.txt + root/camera.txt + root/images/ ("00000 1.234 10.0" lines;
//                images.zip alone is not supported: an InputError says to unzip it).
//   kSimulator   root/times.txt ("index timestamp") + root/camera.yaml + root/images/.
//   kImageFolder root/images/ or root itself holding image files, sorted by file name (byte order,
//                so names should be zero-padded); times from root/times.txt (or images/times.txt)
//                when present, else t_i = i / frame_rate_hz.
// A path to a regular file is opened as a video (kVideo), t_i = i / fps of the container, or of
// DatasetOptions::frame_rate_hz, or the times of a timestamps file (VideoTiming).
//
// Errors at open: a missing path, a folder with no recognised layout or no images, listing files
// that are malformed, non-increasing, list missing images (with the line) or disagree with the
// folder, options that select nothing. Errors at read: see frame_source.h.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "rsslam/io/frame_source.h"

namespace rsslam {

enum class DatasetLayout { kAuto, kImageFolder, kTumMonoVO, kSimulator, kTumRgbd, kAsl, kVideo };
const char* DatasetLayoutName(DatasetLayout layout);

// What kind of file `calibration_path` is, so the caller can pick the parser.
enum class CalibrationKind {
  kNone,
  kProjectYaml,     // camera.yaml written by `rsslam simulate` (project's own YAML)
  kCameraTxt,       // LSD-SLAM / DSO camera.txt
  kKalibrCamchain,  // Kalibr camchain*.yaml (TUM RS-VI has line_delay in it)
  kAslSensorYaml,   // EuRoC mav0/camN/sensor.yaml (intrinsics, distortion, T_BS)
  // No file: a TUM RGB-D folder whose name says its camera (Dataset::tum_rgbd_freiburg), which
  // has published intrinsics (io/dataset_calibration.h).
  kTumRgbdPublished,
};

// What the ground-truth file holds.
enum class GroundTruthKind {
  kNone,
  kTumCamera,  // TUM format "t tx ty tz qx qy qz qw", camera-to-world
  kAslBody,    // ASL csv of the body (IMU / marker); camera = T_w_b * T_BS from `sensor_yaml_path`
};

struct DatasetOptions {
  DatasetLayout layout = DatasetLayout::kAuto;  // force a layout instead of detecting it
  FrameSelection selection;                     // start / max frames / stride
  // Image folder without times.txt: t_i = i / frame_rate_hz; video: the frame rate to use
  // instead of the container's. 0 = none.
  double frame_rate_hz = 0.0;
  // Video only: a file of one timestamp per frame (VideoTiming::timestamps_path).
  std::string video_timestamps_path;
  int asl_camera = 0;  // which mav0/camN
  // A listing that goes on past the last image present (a truncated download or a cut-down copy,
  // e.g. the first 200 frames of a sequence with the full rgb.txt) is an error by default. When
  // true, the sequence ends before the first missing image if every later listed image is missing
  // too; a gap in the middle is still an error.
  bool allow_missing_tail = false;
  void Check() const;  // throws InputError
};

struct Dataset {
  DatasetLayout layout = DatasetLayout::kAuto;
  std::string root;  // the folder (or the video file)
  std::unique_ptr<FrameSource> frames;
  std::string calibration_path;  // empty when none was found
  CalibrationKind calibration_kind = CalibrationKind::kNone;
  // The calibration files looked for (paths or patterns), for the error when none was found.
  std::vector<std::string> calibration_searched;
  // A TUM RGB-D folder (rgb.txt beside depth.txt): which freiburg camera its folder name says
  // (1, 2 or 3; 0 when it does not say); -1 for every other layout.
  int tum_rgbd_freiburg = -1;
  std::string ground_truth_path;  // empty when none was found
  GroundTruthKind ground_truth_kind = GroundTruthKind::kNone;
  std::string sensor_yaml_path;  // ASL: mav0/camN/sensor.yaml (body-to-camera T_BS), else empty
  int64_t listed_frames = -1;    // images in the listing before selection (-1 for video)
};

Dataset OpenDataset(const std::string& path, const DatasetOptions& options = {});

// The TUM RGB-D camera a folder name says: 1, 2 or 3 for "freiburg1".."freiburg3" or a token
// "fr1".."fr3" (rgbd_dataset_freiburg3_teddy, tum-fr3-teddy-first200); 0 when it says none.
int TumRgbdFreiburgFromName(const std::string& folder_name);

}  // namespace rsslam
