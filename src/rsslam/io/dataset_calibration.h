// The calibration a run uses for a dataset, and where it came from: a file given by the user,
// the dataset's own file (io/dataset.h found it), or, for a TUM RGB-D recording with no file,
// the intrinsics TUM publishes for its camera (freiburg1 and 2 with their distortion, freiburg3
// already undistorted). When there is none, the error lists the files searched.
#pragma once

#include <string>

#include "rsslam/io/calibration.h"
#include "rsslam/io/dataset.h"

namespace rsslam {

struct DatasetCalibration {
  Calibration calibration;
  // Where it came from, for the log and summary.json: the file, or "TUM RGB-D freiburgN
  // published intrinsics".
  std::string source;
  // A line for the user when the choice was not a file they can see (published intrinsics);
  // empty otherwise.
  std::string note;
};

// `explicit_path` (non-empty: the user's file), else the dataset's own file, else TUM's
// published intrinsics when dataset.calibration_kind says so. InputError naming the dataset,
// the files searched and what to do (for a TUM RGB-D folder, TUM's values) when none applies.
DatasetCalibration ResolveDatasetCalibration(const Dataset& dataset,
                                             const std::string& explicit_path);

// TUM RGB-D's published colour-camera intrinsics (640 x 480, OpenCV radial-tangential with k3)
// for freiburg 1, 2 or 3; RSSLAM_CHECK on another number.
Calibration TumRgbdCalibration(int freiburg);

}  // namespace rsslam
