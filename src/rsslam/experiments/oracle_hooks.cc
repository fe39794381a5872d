#include "rsslam/experiments/oracle_hooks.h"

#include <utility>

#include "rsslam/rs/motion.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/util/error.h"

namespace rsslam::experiments {

using system::DepthEvent;
using system::RollingShutterMode;

OracleHooks::OracleHooks(const system::SystemOptions& options, SimulatorTruth truth,
                         OracleOptions oracle)
    : options_(options), truth_(std::move(truth)), oracle_(oracle) {
  const bool depth = oracle.keyframe_depth || oracle.depth_after_updates || oracle.velocity ||
                     oracle.known_depth;
  if (depth && !truth_.z_at) throw InputError("", 0, "the depth oracles need the true depth");
  if ((oracle.keyframe_motion || oracle.velocity || oracle.known_motion) && !truth_.T_w_c_at)
    throw InputError("", 0, "the motion oracles need the true motion");
  if (oracle.keyframe_image && !truth_.gs_image_at)
    throw InputError("", 0, "the keyframe-image oracle needs the global-shutter images");
}

const ImageF& OracleHooks::TrueZ(int keyframe_id, double keyframe_t_s) {
  if (z_keyframe_ != keyframe_id) {
    z_ = truth_.z_at(keyframe_t_s);
    RSSLAM_CHECK(z_.width() == options_.camera.width && z_.height() == options_.camera.height);
    z_keyframe_ = keyframe_id;
  }
  return z_;
}

void OracleHooks::OnKeyframeDepth(int id, double t_s, DepthEvent event, DepthMap* depth) {
  if (!truth_.z_at) return;
  if (event != DepthEvent::kUpdated) {
    // The error as the system made it, before any replacement.
    records_.push_back({id, t_s, event == DepthEvent::kReplaced, MeasureTrueDepthError(*depth,
                                                                                      TrueZ(id, t_s))});
  }
  const bool replace = event == DepthEvent::kMade
                           ? oracle_.keyframe_depth || oracle_.depth_after_updates
                           : event == DepthEvent::kUpdated && oracle_.depth_after_updates;
  if (!replace || t_s > oracle_.depth_until_s) return;
  const ImageF& z = TrueZ(id, t_s);
  const float s = TrueDepthScale(*depth, z);
  if (!(s > 0)) return;
  if (oracle_.depth_points > 0 && event == DepthEvent::kMade) {
    const SpreadPoints points = SelectSpreadPoints(*depth, oracle_.depth_points);
    if (oracle_.depth_points_correct_all) {
      CorrectTowardsTrueDepth(z, s, points, depth);
    } else {
      const std::vector<uint8_t> mask = SpreadPointsMask(*depth, points);
      ReplaceWithTrueDepth(z, s, depth, &mask);
    }
  } else {
    ReplaceWithTrueDepth(z, s, depth);
  }
}

void OracleHooks::OnKeyframeImage(double t_s, const ImageF& raw, ImageF* image) {
  if (oracle_.keyframe_image) {
    *image = truth_.gs_image_at(t_s);
  } else if (oracle_.keyframe_motion &&
             options_.rolling_shutter.mode == RollingShutterMode::kAware) {
    *image = RectifyWithTruth(t_s, raw, /*every_row=*/true, /*translation=*/true, 2.0);
  }
}

std::optional<ImageF> OracleHooks::Rectify(double t_s, const ImageF& raw) {
  if (!oracle_.known_motion) return std::nullopt;
  const bool translation = options_.rolling_shutter.mode != RollingShutterMode::kRectifyRotation;
  return RectifyWithTruth(t_s, raw, oracle_.every_row, translation, oracle_.plane_depth_m);
}

std::optional<Vec6> OracleHooks::HeldVelocity(double t_s, int keyframe_id, double keyframe_t_s,
                                              const DepthMap& keyframe_depth) {
  if (!oracle_.velocity) return std::nullopt;
  // The keyframe's units are metres / s (TrueDepthScale).
  const float s = TrueDepthScale(keyframe_depth, TrueZ(keyframe_id, keyframe_t_s));
  if (!(s > 0)) return std::nullopt;
  return TrueReadoutVelocity(truth_.T_w_c_at, t_s, options_.timing.readout_s, s);
}

ImageF OracleHooks::RectifyWithTruth(double t_s, const ImageF& raw, bool every_row,
                                     bool translation, double plane_depth_m) const {
  rs::RectifierOptions ro = options_.rolling_shutter.rectifier;
  ro.model = translation ? rs::RectifyModel::kRotationTranslation : rs::RectifyModel::kRotation;
  ro.plane_depth = plane_depth_m;
  rs::InverseDepthGrid grid;
  const bool depth = oracle_.known_depth || oracle_.keyframe_motion;
  if (translation && depth && truth_.z_at) {
    grid = TrueDepthGrid(truth_.z_at(t_s), ro.grid_step_px, plane_depth_m);
  }
  const double t_end = t_s + options_.timing.readout_s;  // the last exposed row
  const rs::IntraFrameMotion motion(t_s, truth_.T_w_c_at(t_s), t_end, truth_.T_w_c_at(t_end));
  const rs::RowWarp warp =
      every_row ? rs::RowWarp(options_.camera, options_.timing, truth_.T_w_c_at, t_s, ro,
                              std::move(grid))
                : rs::RowWarp(options_.camera, options_.timing, motion, t_s, ro, std::move(grid));
  ImageF out;
  rs::RectifyImage(raw, warp, &out);
  return out;
}

}  // namespace rsslam::experiments
