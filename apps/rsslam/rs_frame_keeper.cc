#include "rs_frame_keeper.h"

#include <cmath>
#include <filesystem>

#include "rsslam/image/image_io.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/rs/trajectory_motion.h"
#include "stability_runner.h"

namespace rsslam::app {

void RsFrameKeeper::Offer(const system::FrameResult& r, const ImageF& image) {
  if (!(readout_s_ > 0.0) || !r.tracked()) return;
  const SO3 R_w_c = r.T_w_c.so3();
  if (have_previous_ && r.t_s > previous_t_s_) {
    // Angular speed between the last two tracked frames, times the readout time.
    const double rad = (previous_R_w_c_.Inverse() * R_w_c).Log().norm();
    const double deg = rad / (r.t_s - previous_t_s_) * readout_s_ * 180.0 / M_PI;
    if (deg > best_deg_) {
      best_deg_ = deg;
      best_index_ = r.index;
      best_t_s_ = r.t_s;
      best_image_ = image;
    }
  }
  have_previous_ = true;
  previous_t_s_ = r.t_s;
  previous_R_w_c_ = R_w_c;
}

void RsFrameKeeper::Write(const std::string& out_dir, const Trajectory& T_w_c,
                          const PinholeCamera& camera, const RollingShutterTiming& timing) const {
  if (best_index_ < 0 || T_w_c.size() < 2 || !(timing.readout_s > 0.0)) return;
  const double t_last = best_t_s_ + timing.readout_s;
  const rs::IntraFrameMotion motion = rs::MotionFromTrajectory(T_w_c, best_t_s_, t_last);
  rs::RectifierOptions ro;
  ro.model = rs::RectifyModel::kRotation;
  const rs::RowWarp warp(camera, timing, motion, best_t_s_, ro);
  ImageF rectified;
  std::vector<uint8_t> valid;
  rs::RectifyImage(best_image_, warp, &rectified, &valid);
  for (int y = 0; y < rectified.height(); ++y) {
    float* row = rectified.row(y);
    const uint8_t* v = valid.data() + static_cast<size_t>(y) * rectified.width();
    for (int x = 0; x < rectified.width(); ++x) {
      if (!v[x]) row[x] = 0.0f;  // sees nothing of the input, as rsslam rectify writes it
    }
  }
  const std::filesystem::path dir(out_dir);
  SaveImagePng8(best_image_, (dir / "rs_frame_raw.png").string());
  SaveImagePng8(rectified, (dir / "rs_frame_rectified.png").string());
  const double final_deg =
      (motion.T_ref_c(best_t_s_).so3().Inverse() * motion.T_ref_c(t_last).so3()).Log().norm() *
      180.0 / M_PI;
  WriteJsonFile((dir / "rs_frame.json").string(),
                {{"index", best_index_},
                 {"t_s", best_t_s_},
                 {"readout_s", timing.readout_s},
                 {"rotation_during_readout_deg", final_deg},
                 {"model", "rotation (eq. 3.2), the run's final trajectory over the readout"}});
}

}  // namespace rsslam::app
