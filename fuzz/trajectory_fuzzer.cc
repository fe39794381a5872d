// Fuzzes the trajectory readers: the same bytes go to the TUM, KITTI and EuRoC readers (and the
// format guess); when the input holds a form feed ('\f'), the bytes before it are KITTI poses and
// the bytes after it the KITTI times file. Any input must read or raise InputError, and what
// reads must keep the promises of trajectory_io.h: finite, strictly increasing stamps, unit
// quaternions, finite translations, one frame index per pose.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fuzz_file.h"
#include "rsslam/io/trajectory_io.h"
#include "rsslam/util/error.h"

namespace {

void CheckPromises(const rsslam::TrajectoryFile& f) {
  if (f.poses.empty() || f.frame_index.size() != f.poses.size()) std::abort();
  for (size_t i = 0; i < f.poses.size(); ++i) {
    const rsslam::StampedPose& p = f.poses[i];
    if (!std::isfinite(p.t) || (i > 0 && !(p.t > f.poses[i - 1].t))) std::abort();
    if (!p.T_w_c.translation().allFinite()) std::abort();
    const double qn = p.T_w_c.so3().quaternion().norm();
    if (!(std::abs(qn - 1.0) < 1e-9)) std::abort();
  }
}

template <typename Read>
void Try(Read read) {
  try {
    CheckPromises(read());
  } catch (const rsslam::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string tum = rsslam::fuzz::WriteScratchFile("trajectory.txt", data, size);
  const std::string csv = rsslam::fuzz::WriteScratchFile("trajectory.csv", data, size);
  Try([&] { return rsslam::ReadTumTrajectory(tum); });
  Try([&] { return rsslam::ReadKittiPoses(tum); });
  Try([&] { return rsslam::ReadEurocGroundTruth(csv); });
  try {
    const rsslam::TrajectoryFormat format = rsslam::GuessTrajectoryFormat(tum);
    Try([&] { return rsslam::ReadTrajectoryFile(tum, format); });
  } catch (const rsslam::InputError&) {
  }
  const void* ff = std::memchr(data, '\f', size);
  if (ff != nullptr) {
    const size_t split = static_cast<const uint8_t*>(ff) - data;
    const std::string poses = rsslam::fuzz::WriteScratchFile("poses.txt", data, split);
    const std::string times =
        rsslam::fuzz::WriteScratchFile("times.txt", data + split + 1, size - split - 1);
    Try([&] { return rsslam::ReadKittiPoses(poses, times); });
  }
  return 0;
}
