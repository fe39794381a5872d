// Experiments: ground truth put into one place of the loop at a time (on the simulator, which
// knows the scene's depth, the global-shutter image and the motion at every row), to measure
// which estimate limits the accuracy of a rolling-shutter mode end to end. Nothing here is used
// unless System::SetOracle is called (`rsslam run --rs-oracle-*`).
#pragma once

#include <functional>

#include "rsslam/geometry/se3.h"
#include "rsslam/image/image.h"
#include "rsslam/map/depth_map.h"
#include "rsslam/rs/rectifier.h"

namespace rsslam::system {

struct OracleInputs {
  // z-depth in metres of every pixel of the camera at first-row time t_s (the simulator's
  // global-shutter depth), 0 where none. Needed by keyframe_depth and velocity (the map's scale).
  std::function<ImageF(double)> z_at;
  // The same for a raw rolling-shutter keyframe (RollingShutterOptions::aware_keyframe raw),
  // whose pixels belong to their rows' cameras: each row's z-depth in the camera of that row's
  // pose (the simulator's rolling-shutter depth). Empty: z_at.
  std::function<ImageF(double)> raw_z_at;
  // New keyframes' inverse depth replaced by the true one in the keyframe's scale (TrueDepthScale,
  // ReplaceWithTrueDepth), at the pixels that have an estimate; the depth updates then refine it.
  bool keyframe_depth = false;
  bool depth_after_updates = false;  // ... and again after every depth update of the keyframe
  // Only keyframes made up to this first-row time (e.g. the bootstrap's, to see whether later
  // keyframes inherit their depth error or make their own).
  double depth_until_s = 1e300;
  // New keyframes' image: this one (the global-shutter image at the keyframe's first-row time).
  std::function<ImageF(double)> keyframe_image_at;
  // The true camera-to-world motion (metres; e.g. the simulator's groundtruth_dense.txt).
  std::function<SE3(double)> T_w_c_at;
  // Aware mode: new keyframes rectified with T_w_c_at's row poses (eq. 3.5 with z_at's depth
  // when given, else the plane at 2 m), not with the tracked pose and velocity.
  bool keyframe_motion = false;
  // Aware mode: the velocity is the true mean velocity over the readout (TrueReadoutVelocity,
  // in the keyframe's scale from z_at), held there while the aware tracker estimates the pose
  // (a stiff velocity prior, no motion prior); rectification and the depth update use it.
  bool velocity = false;
  // With z_at: each keyframe's depth error when it is made and when it is replaced
  // (System::oracle_depth_records), before any replacement by the true depth.
  bool record_depth_error = false;

  bool any() const {
    return keyframe_depth || depth_after_updates || keyframe_image_at || keyframe_motion ||
           velocity;
  }
};

// The keyframe's scale against the truth: the median over the pixels with an estimate and a
// true depth of idepth · z (inverse depth in keyframe units = s / z in metres, so keyframe
// lengths = metres / s). 0 when no pixel has both.
float TrueDepthScale(const DepthMap& depth, const ImageF& z_m);

// idepth and idepth_smoothed := s / z where the map has an estimate and z > 0 (the variances,
// validity and the set of estimated pixels stay); estimates without a true depth are dropped.
void ReplaceWithTrueDepth(const ImageF& z_m, float s, DepthMap* depth);

// How far a keyframe's depth is from the truth in its own scale s (TrueDepthScale): over the
// pixels with an estimate and a true depth, e = ln(idepth · z / s); its median and 90th
// percentile of |e|, its mean, and the slopes of a least-squares plane e ≈ a + b_x x_n + b_y y_n
// (x_n, y_n in [−1, 1] across the image): a slope means a tilt of the map, e.g. the rows'
// geometry of a rolling shutter handled wrongly.
struct TrueDepthError {
  int points = 0;
  float scale = 0;
  double median_abs = 0, p90_abs = 0, mean = 0;
  double slope_x = 0, slope_y = 0;
};
TrueDepthError MeasureTrueDepthError(const DepthMap& depth, const ImageF& z_m);

// One keyframe's depth error (System::oracle_depth_records).
struct OracleDepthRecord {
  int keyframe_id = 0;
  double t_s = 0;
  bool final = false;  // when it was replaced as the current keyframe (else: when it was made)
  TrueDepthError error;
};

// The mean velocity over a readout, (v, ω) in the first-row camera per second as the aware
// tracker's model T_c0_c(τ) = [Exp(τ ω) | τ v] (tracking/rs_projection.h), from the truth at the
// first and last row: ω = Log(R_c0_c(t_r)) / t_r, v = t_c0_c(t_r) / t_r; v in metres / s.
Vec6 TrueReadoutVelocity(const std::function<SE3(double)>& T_w_c_at, double t_s, double readout_s,
                         double metres_per_unit = 1.0);

// The scene's inverse depth at the rectifier's grid nodes from a true z-depth image (the plane
// at `plane_depth_m` where it has none), for rs::RowWarp.
rs::InverseDepthGrid TrueDepthGrid(const ImageF& z_m, int grid_step_px, double plane_depth_m);

}  // namespace rsslam::system
