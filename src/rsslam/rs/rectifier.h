// Row-wise rolling-shutter rectification (thesis §3.1, eqs. 2.26, 3.1–3.5).
//
// A rolling-shutter image is many images: row r was exposed at t_row = t_f + (r/H) t_r
// (eq. 3.4, per-frame t_r, DESIGN.md §4). Rectification re-projects every row into the camera at
// the first-row time t_f, giving the global-shutter image the tracker and depth estimation expect.
//
// Per row the thesis maps an RS pixel y to the rectified pixel x by
//   x = K R(t_f) D(t_f) D(t_row)⁻¹ R(t_row)ᵀ K⁻¹ y                        (eq. 3.5)
// with R(t) the rotation and D(t) = I + d(t) e₃ᵀ the translation of the camera at time t. D is a
// plane-induced model: a pure translation moves a pixel by an amount that depends on its depth,
// which a per-row 3×3 map cannot know, so the scene is taken to be a fronto-parallel plane at
// depth Z_p. We use Z_p = 1 in the keyframe's scale by default because LSD-SLAM normalises every
// keyframe to mean inverse depth 1 (depth/), so the plane sits at the scene's typical depth and
// the error grows only with a point's departure from it. The rotation-only variant (eq. 3.2,
// D = I) is exact for any depth under pure rotation.
//
// Producing the rectified image needs the inverse map: which RS pixel lands on rectified pixel x
// depends on the RS row, which is unknown. Per row we build the plane-induced homography from the
// t_f camera to the row camera, H_r = K (R_row_f + t_row_f e₃ᵀ / Z_p) K⁻¹ (the inverse of eq. 3.5's
// per-row map), and solve y = H_{r(y)} x by fixed-point iteration on the row r (it converges when
// the image moves less than one row per row of readout, i.e. for any hand-held motion). The exact
// solution is computed on a coarse grid and bilinearly interpolated in between (the map is smooth),
// then the RS image is sampled bilinearly: no holes, no forward-splatting aliasing.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/image/image.h"
#include "rsslam/rs/motion.h"

namespace rsslam::rs {

enum class RectifyModel {
  kRotation,             // eq. 3.2: D = I
  kRotationTranslation,  // eq. 3.5: plane-induced translation at depth plane_depth
};

struct RectifierOptions {
  RectifyModel model = RectifyModel::kRotationTranslation;
  // Z_p of the fronto-parallel plane the translation model assumes, in the motion's units
  // (keyframe scale: 1 = the keyframe's mean depth after normalisation).
  double plane_depth = 1.0;
  // Fixed-point iterations on the row; 2–3 reach 1e-3 px for hand-held motion.
  int fixed_point_iterations = 5;
  // Spacing of the grid on which the inverse map is solved exactly (pixels); 8 keeps the
  // interpolation error below 1e-3 px for hand-held motion and the cost ~1 ms per VGA frame.
  int grid_step_px = 8;
  void Check() const;  // throws InputError
};

// The per-row warp of one frame.
class RowWarp {
 public:
  // `motion` gives T_ref_c at any time; `t_first_row_s` is the frame's first-row time t_f.
  RowWarp(const PinholeCamera& camera, const RollingShutterTiming& timing,
          const IntraFrameMotion& motion, double t_first_row_s, const RectifierOptions& options);

  // The RS pixel whose content belongs at rectified pixel x (the inverse map).
  Eigen::Vector2d SourcePixel(const Eigen::Vector2d& x_rectified) const;
  // The rectified pixel of RS pixel y (the forward map, eq. 3.5 per row).
  Eigen::Vector2d RectifiedPixel(const Eigen::Vector2d& y_rs) const;

  // True when every row has the same pose as the first (nothing to rectify).
  bool IsIdentity() const { return identity_; }

  const PinholeCamera& camera() const { return camera_; }
  const RectifierOptions& options() const { return options_; }

 private:
  // H_r (t_f camera → row camera) at a fractional row, linear between the two nearest rows.
  Eigen::Vector3d MapToRow(const Eigen::Vector3d& x_h, double row) const;

  PinholeCamera camera_;
  RectifierOptions options_;
  std::vector<Eigen::Matrix3d> H_row_f_;  // one per image row
  bool identity_ = false;
};

// Writes the rectified image (same size and camera) and, if `valid` is given, 1 where the source
// pixel lies inside the RS image (pixels outside are filled from the nearest border pixel so
// gradients stay small there; they must be ignored by consumers through the mask).
void RectifyImage(const ImageF& rs_image, const RowWarp& warp, ImageF* rectified,
                  std::vector<uint8_t>* valid = nullptr);

}  // namespace rsslam::rs
