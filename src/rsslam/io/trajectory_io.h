// Trajectory files: TUM (what `run` writes and the TUM / evo tools read), KITTI odometry poses
// (+ an optional times file) and EuRoC / ASL ground-truth csv.
//
// Every reader returns camera-to-world poses T_w_c and promises: stamps finite and strictly
// increasing, quaternions normalised (a zero quaternion is rejected), rotation matrices
// re-orthonormalised. Anything else is an InputError "file:line: what".
//
// Time-stamped files (TUM, EuRoC) are read as evo and the TUM benchmark tools read them, where
// real files (TUM's own fr2_desk ground truth) repeat a stamp or step back in time:
//  - TUM's associate.py keeps a file as a dict keyed by stamp, so line order does not matter
//    (pairs are chosen by time difference) and a repeated stamp silently keeps the last line;
//  - evo keeps the file's order and associates each pose with the argmin of |dt|, so of two
//    equal stamps the first line is used.
// We sort the poses by time (stably) and keep the first line of each repeated stamp, as evo's
// pairs do, and say so: each such line becomes a warning "file:line: ..." in
// TrajectoryFile::warnings, which apps/ prints. frame_index is then the order after sorting.
// KITTI poses are ordered by frame and stay strict.
#pragma once

#include <string>
#include <vector>

#include "rsslam/geometry/se3.h"
#include "rsslam/geometry/trajectory.h"

namespace rsslam {

enum class TrajectoryFormat {
  kTum,    // "t tx ty tz qx qy qz qw" per line, '#' comments
  kKitti,  // 12 numbers (3x4 row-major T_w_c) per line, or 13 with a leading frame index
  kEuroc,  // "#timestamp [ns], p_RS_R xyz, q_RS wxyz, ..." csv
};

// A trajectory as read from a file, with what the file says about frames and times.
struct TrajectoryFile {
  std::string path;
  Trajectory poses;
  // Frame number of each pose: KITTI's index column (or line order), else the order in the file.
  std::vector<long long> frame_index;
  // False for KITTI poses without a times file: then poses[i].t is the frame index in seconds'
  // place, useful for ordering only.
  bool has_times = true;
  // "file:line: what" for each repeated or out-of-order stamp that was resolved (see above).
  std::vector<std::string> warnings;
};

// TUM: comments ('#'), blank lines, and runs of spaces / tabs are accepted.
TrajectoryFile ReadTumTrajectory(const std::string& path);
// Writes "t tx ty tz qx qy qz qw" with enough digits to read back the same doubles.
void WriteTumTrajectory(const std::string& path, const Trajectory& poses);

// KITTI poses; `times_path` (one time in seconds per line, as KITTI's times.txt) may be empty.
// With a times file the pose count must match, and a 13-column file's index selects the line of
// the times file.
TrajectoryFile ReadKittiPoses(const std::string& poses_path, const std::string& times_path = "");
void WriteKittiPoses(const std::string& path, const Trajectory& poses);

// EuRoC ground truth: the body (IMU) pose T_w_b at a time in nanoseconds; with `T_b_c` the camera
// pose is returned: T_w_c = T_w_b * T_b_c. Extra columns (velocity, biases) are ignored.
TrajectoryFile ReadEurocGroundTruth(const std::string& csv_path, const SE3& T_b_c = SE3());

// ".csv" -> EuRoC; else the number of fields of the first data line: 8 -> TUM, 12/13 -> KITTI.
TrajectoryFormat GuessTrajectoryFormat(const std::string& path);
TrajectoryFormat ParseTrajectoryFormat(const std::string& name);  // "tum" | "kitti" | "euroc"

// Dispatch on `format`; `times_path` is only used for KITTI, `T_b_c` only for EuRoC.
TrajectoryFile ReadTrajectoryFile(const std::string& path, TrajectoryFormat format,
                                  const std::string& times_path = "", const SE3& T_b_c = SE3());

}  // namespace rsslam
