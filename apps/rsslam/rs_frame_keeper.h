// One rolling-shutter frame of a run, kept for the report (`rsslam view`): the frame whose
// tracked motion turned the camera most during its readout. At the end of the run it is written
// raw beside the image rectified with the run's own final trajectory over its readout (rotation
// model, eq. 3.2, which needs no depth), as rsslam rectify --model rotation would:
//   rs_frame_raw.png, rs_frame_rectified.png   the undistorted input and its rectification
//   rs_frame.json                              frame index, time, rotation during the readout
// Nothing is kept or written for a global-shutter camera (readout 0).
#pragma once

#include <string>

#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/geometry/trajectory.h"
#include "rsslam/image/image.h"
#include "rsslam/system/observer.h"

namespace rsslam::app {

class RsFrameKeeper {
 public:
  explicit RsFrameKeeper(double readout_s) : readout_s_(readout_s) {}

  // Every frame as it is run, with the image given to the system (undistorted).
  void Offer(const system::FrameResult& result, const ImageF& image);

  // Writes the three files into `out_dir`; nothing when no frame was kept. `T_w_c` is the run's
  // final trajectory (System::FrameTrajectory).
  void Write(const std::string& out_dir, const Trajectory& T_w_c, const PinholeCamera& camera,
             const RollingShutterTiming& timing) const;

 private:
  double readout_s_;
  bool have_previous_ = false;
  double previous_t_s_ = 0.0;
  SO3 previous_R_w_c_;
  double best_deg_ = -1.0;  // rotation during the readout of the kept frame (tracked motion)
  int64_t best_index_ = -1;
  double best_t_s_ = 0.0;
  ImageF best_image_;
};

}  // namespace rsslam::app
