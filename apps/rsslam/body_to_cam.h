// The body-to-camera transform T_b_c that turns a body (IMU) trajectory into a camera one
// (T_w_c = T_w_b · T_b_c), as `eval --body-to-cam` and `simulate --body-to-cam` take it.
#pragma once

#include <string>

#include "rsslam/geometry/se3.h"

namespace rsslam::app {

// "tx ty tz qx qy qz qw", 12 / 16 numbers of a row-major matrix (EuRoC's sensor.yaml T_BS), or
// the path of a calibration file that has one (EuRoC sensor.yaml T_BS, Kalibr T_cam_imu).
SE3 ParseBodyToCamera(const std::string& text);

}  // namespace rsslam::app
