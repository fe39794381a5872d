#include "rsslam/system/global_shutter_keyframe.h"

#include <algorithm>
#include <vector>

#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/propagate.h"
#include "rsslam/rs/invalid_region.h"
#include "rsslam/rs/motion.h"

namespace rsslam::system {

Keyframe GlobalShutterTwin(const Keyframe& raw, const PinholeCamera& camera,
                           const GlobalShutterTwinOptions& options) {
  if (!raw.rows.moving()) return raw;
  const double t_r = raw.rows.timing.readout_s;
  // The readout's motion in the keyframe's own frame: T_kf_row(τ) (R1), a straight line between
  // the first and the last row as rs/motion.h interpolates it.
  const rs::IntraFrameMotion motion(0.0, SE3(), t_r, PoseAtRowTime(SE3(), raw.rows.velocity, t_r));
  rs::RectifierOptions ro = options.rectifier;
  ro.model = rs::RectifyModel::kRotationTranslation;
  ro.plane_depth = ro.plane_depth / std::max(1e-3f, depth::MeanIdepth(raw.depth));
  // Each node's depth: the keyframe's at the same pixel (its row camera's, a few pixels and
  // millimetres from the first-row camera's: enough for the translation model).
  rs::InverseDepthGrid grid =
      rs::WarpKeyframeDepthToGrid(raw.depth, camera, SE3(), ro.grid_step_px, options.depth_grid);
  const rs::RowWarp warp(camera, raw.rows.timing, motion, 0.0, ro, std::move(grid));
  ImageF image;
  std::vector<uint8_t> valid;
  rs::RectifyImage(raw.frame.image(0), warp, &image, &valid);

  Keyframe twin;
  twin.frame = Frame::Build(raw.frame.id, raw.frame.timestamp_s, image, camera, options.num_levels,
                            /*gradients=*/false);
  twin.frame.T_w_c = raw.frame.T_w_c;
  twin.S_w_kf = raw.S_w_kf;
  depth::PropagateDepth(raw, SE3(), options.propagate, &twin);  // twin.rows: no motion
  rs::DropInvalidDepth(valid, options.invalid_margin_px, &twin.depth);
  return twin;
}

}  // namespace rsslam::system
