// Realistic calibrations of each camera model, for tests and benchmarks: the EuRoC cam0
// radial-tangential lens, an LSD-SLAM-like FOV lens and a TUM RS-VI-like fisheye (with a longer
// focal length, so the corners stay below 90°).
#pragma once

#include <utility>
#include <vector>

#include "rsslam/camera/camera_model.h"

namespace rsslam {

inline CameraModelSpec MakeCameraSpec(CameraModelType type, int width, int height, double fx,
                                      double fy, double cx, double cy,
                                      std::vector<double> distortion) {
  CameraModelSpec s;
  s.type = type;
  s.width = width;
  s.height = height;
  s.fx = fx;
  s.fy = fy;
  s.cx = cx;
  s.cy = cy;
  s.distortion = std::move(distortion);
  return s;
}

inline CameraModelSpec EurocCam0Spec() {
  return MakeCameraSpec(CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375,
                        {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05});
}

inline CameraModelSpec RsViLikeFisheyeSpec() {
  return MakeCameraSpec(CameraModelType::kEquidistant, 512, 512, 300, 300, 255.5, 255.5,
                        {0.0034823894, 0.00071503484, -0.0020532361, 0.00020293673});
}

}  // namespace rsslam
