// rsslam as a library: track a dataset (any layout `rsslam run` reads, with its calibration)
// and print the corrected trajectory, camera-to-world, TUM format.
#include <cstdio>

#include "rsslam/io/calibration.h"
#include "rsslam/io/dataset.h"
#include "rsslam/system/system.h"

int main(int argc, char** argv) {
  if (argc != 2) return 1;
  rsslam::Dataset dataset = rsslam::OpenDataset(argv[1]);
  const rsslam::Calibration calib = rsslam::LoadCalibration(dataset.calibration_path);
  rsslam::system::SystemOptions options;
  options.camera = calib.output;          // the pinhole camera after undistortion
  options.timing = calib.rolling_shutter;  // readout time t_r
  options.rolling_shutter.mode = rsslam::system::RollingShutterMode::kRectify;
  rsslam::system::System slam(options);
  const rsslam::Undistorter undistorter = calib.MakeUndistorter();
  for (rsslam::DatasetFrame f; dataset.frames->Next(&f);) {
    slam.Feed(f.index, f.t_s, undistorter.Undistort(f.image));
  }
  slam.Finish();
  for (const rsslam::StampedPose& p : slam.FrameTrajectory()) {
    const auto& t = p.T_w_c.translation();
    const auto& q = p.T_w_c.so3().quaternion();
    std::printf("%.6f %g %g %g %g %g %g %g\n", p.t, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  }
  return 0;
}
