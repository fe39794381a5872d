#include "body_to_cam.h"

#include <filesystem>
#include <vector>

#include "rsslam/io/calibration.h"
#include "rsslam/util/error.h"
#include "rsslam/util/text.h"

namespace rsslam::app {

SE3 ParseBodyToCamera(const std::string& text) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(text, ec)) {
    const Calibration calib = LoadCalibration(text);
    if (!calib.T_body_cam)
      throw InputError(text, 0, "--body-to-cam: expected a body-to-camera transform (T_BS) here");
    return *calib.T_body_cam;
  }
  const std::vector<std::string> f = SplitFields(text, /*commas=*/true);
  std::vector<double> v;
  for (const std::string& s : f) v.push_back(ParseFiniteDouble(s, "", 0, "--body-to-cam entry"));
  if (v.size() == 7) {
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (!(q.norm() > 1e-6)) throw InputError("", 0, "--body-to-cam: zero quaternion");
    return SE3(SO3(q), Vec3(v[0], v[1], v[2]));
  }
  if (v.size() == 12 || v.size() == 16) {
    Eigen::Matrix<double, 3, 4> m;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) m(r, c) = v[4 * r + c];
    }
    return SE3::FromMatrix(m);
  }
  throw InputError("", 0,
                   "--body-to-cam: expected 7 numbers (tx ty tz qx qy qz qw), a 3x4 / 4x4 "
                   "row-major matrix or a calibration file, found " +
                       std::to_string(v.size()) + " numbers");
}

}  // namespace rsslam::app
