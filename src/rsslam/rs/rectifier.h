// Row-wise rolling-shutter rectification (thesis §3.1, eqs. 2.26, 3.1–3.5).
//
// A rolling-shutter image is many images: row r was exposed at t_row = t_f + (r/H) t_r
// (eq. 3.4, per-frame t_r, DESIGN.md §4). Rectification re-projects every row into the camera at
// the first-row time t_f, giving the global-shutter image the tracker and depth estimation expect.
//
// Per row the thesis maps an RS pixel y to the rectified pixel x by
//   x = K R(t_f) D(t_f) D(t_row)⁻¹ R(t_row)ᵀ K⁻¹ y                        (eq. 3.5)
// with R(t) the rotation and D(t) = I + d(t) e₃ᵀ the translation of the camera at time t.
//
// What depth each model assumes. A pure rotation moves a pixel independently of its depth; a
// translation t moves it by K t / Z, so it needs the depth Z of the point seen at the pixel.
// Written as the map from the t_f camera to the row camera of a rectified pixel x (homogeneous,
// x₃ = 1) whose point has inverse depth ρ = 1/Z in the t_f camera:
//   y ≃ K R_row_f K⁻¹ x + ρ K t_row_f                                     (A_r x + ρ b_r)
// (back-project x at depth 1/ρ, move into the row camera, project). The three models differ
// only in ρ:
//   kRotation             eq. 3.2, D = I: ρ = 0 (points at infinity); exact for any depth under
//                         pure rotation, ignores the translation.
//   kRotationTranslation  eq. 3.5 (plane-induced): ρ = 1 / plane_depth for every pixel, a
//                         fronto-parallel plane. A per-row 3×3 map cannot know a pixel's depth,
//                         hence the thesis' plane; the system puts it at the keyframe's mean depth
//                         (LSD-SLAM normalises keyframes to mean inverse depth 1), and the error
//                         grows with a point's departure from it: on the simulator's fast preset
//                         (~3 cm of travel during the readout, 15 px / Z[m] at f = 500) one plane
//                         for a 1–4 m room leaves several pixels.
//   kRotationTranslation with an InverseDepthGrid: ρ of each node of the rectifier's grid (below),
//                         e.g. the keyframe's semi-dense depth moved into the frame
//                         (rs/depth_grid.h). Exact wherever the node's depth is the scene's; the
//                         plane remains the model of a warp without a grid.
//
// Producing the rectified image needs the inverse map: which RS pixel lands on rectified pixel x
// depends on the RS row, which is unknown. Per row we keep A_r = K R_row_f K⁻¹ and
// b_r = K t_row_f (t_f camera → row camera, the inverse of eq. 3.5's per-row map) and solve
// y = A_{r(y)} x + ρ b_{r(y)} by fixed-point iteration on the row r (it converges when the image
// moves less than one row per row of readout, i.e. for any hand-held motion). The exact solution
// is computed on a coarse grid of nodes (RectifyGrid) and bilinearly interpolated in between (the
// map is smooth where the depth is), then the RS image is sampled bilinearly: no holes, no
// forward-splatting aliasing. With per-node depth the map is as smooth as the grid's inverse
// depth: a depth edge is blurred over one grid cell.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/image/image.h"
#include "rsslam/rs/motion.h"
#include "rsslam/util/option_spec.h"

namespace rsslam::rs {

enum class RectifyModel {
  kRotation,             // eq. 3.2: D = I (depth ignored)
  kRotationTranslation,  // eq. 3.5: translation at depth plane_depth, or per grid node (above)
};

// How RectifyImage samples the rolling-shutter image at the (fractional) source position.
enum class RectifyInterpolation {
  kBilinear,
  kBicubic,  // Catmull–Rom (ImageF::Bicubic)
};

struct RectifierOptions {
  RectifyModel model = RectifyModel::kRotationTranslation;
  RectifyInterpolation interpolation = RectifyInterpolation::kBilinear;
  // Z_p of the fronto-parallel plane the translation model assumes, in the motion's units
  // (keyframe scale: 1 = the keyframe's mean depth after normalisation).
  double plane_depth = 1.0;
  // Fixed-point iterations on the row; 2–3 reach 1e-3 px for hand-held motion.
  int fixed_point_iterations = 5;
  // Spacing of the grid on which the inverse map is solved exactly (pixels); 8 keeps the
  // interpolation error below 1e-3 px for hand-held motion (cost: docs/experiments.md).
  int grid_step_px = 8;
  void Check() const;  // throws InputError
  template <class V>
  void Visit(V& v) {
    v(plane_depth, Opt("plane_depth", "Plane of the translation model (eq. 3.5), x mean depth")
                       .Above(0));
    v(fixed_point_iterations, Opt("fixed_point_iterations", "Steps on the row").Range(1, 50));
    v(grid_step_px, Opt("grid_step_px", "Grid of exact inverse-map nodes").Unit("px").Range(1, 64));
  }
};

// The nodes on which RectifyImage solves the inverse map exactly: every step_px pixels along both
// axes, plus the last column and row (node i is at pixel min(i · step_px, width − 1)).
struct RectifyGrid {
  int width = 0, height = 0, step_px = 0;
  int nodes_x = 0, nodes_y = 0;
  static RectifyGrid For(int width, int height, int step_px);
  int NodeX(int i) const { return i * step_px < width - 1 ? i * step_px : width - 1; }
  int NodeY(int j) const { return j * step_px < height - 1 ? j * step_px : height - 1; }
  size_t size() const { return static_cast<size_t>(nodes_x) * nodes_y; }
  bool operator==(const RectifyGrid& o) const {
    return width == o.width && height == o.height && step_px == o.step_px;
  }
};

// Inverse depth ρ = 1/Z of the scene at every node of a RectifyGrid, in the camera at the frame's
// first-row time t_f and in the units of the motion's translation (keyframe units in the system).
struct InverseDepthGrid {
  RectifyGrid grid;
  std::vector<float> idepth;  // per node, row-major (nodes_x per row); > 0 and finite

  bool empty() const { return idepth.empty(); }
  float at(int i, int j) const { return idepth[static_cast<size_t>(j) * grid.nodes_x + i]; }
};

// The per-row warp of one frame.
class RowWarp {
 public:
  // `motion` gives T_ref_c at any time; `t_first_row_s` is the frame's first-row time t_f.
  // `idepth` (optional, kRotationTranslation only): the scene's inverse depth at the grid nodes
  // of this camera and options.grid_step_px; empty: the plane at options.plane_depth.
  RowWarp(const PinholeCamera& camera, const RollingShutterTiming& timing,
          const IntraFrameMotion& motion, double t_first_row_s, const RectifierOptions& options,
          InverseDepthGrid idepth = {});
  // The same with every row's pose from `T_ref_c_at` itself (e.g. a dense ground truth, whose
  // motion over the readout need not be the straight line between its two ends).
  RowWarp(const PinholeCamera& camera, const RollingShutterTiming& timing,
          const std::function<SE3(double)>& T_ref_c_at, double t_first_row_s,
          const RectifierOptions& options, InverseDepthGrid idepth = {});

  // The RS pixel whose content belongs at rectified pixel x (the inverse map), for a point at
  // the model's depth (the plane; infinity for kRotation) ...
  Eigen::Vector2d SourcePixel(const Eigen::Vector2d& x_rectified) const;
  // ... or at inverse depth `idepth` in the t_f camera (ignored by kRotation).
  Eigen::Vector2d SourcePixel(const Eigen::Vector2d& x_rectified, double idepth) const;
  // The rectified pixel of RS pixel y (the forward map, eq. 3.5 per row), likewise.
  Eigen::Vector2d RectifiedPixel(const Eigen::Vector2d& y_rs) const;
  Eigen::Vector2d RectifiedPixel(const Eigen::Vector2d& y_rs, double idepth) const;

  // The inverse depth RectifyImage uses at grid node (i, j): the grid's, else the plane's
  // (0 for kRotation).
  double NodeInverseDepth(int i, int j) const;
  // The model's inverse depth without a grid: 1 / plane_depth, 0 for kRotation.
  double plane_idepth() const { return plane_idepth_; }
  bool has_depth_grid() const { return !idepth_.empty(); }

  // True when every row has the same pose as the first (nothing to rectify).
  bool IsIdentity() const { return identity_; }

  const PinholeCamera& camera() const { return camera_; }
  const RectifierOptions& options() const { return options_; }

 private:
  // A_r x + ρ b_r (t_f camera → row camera) at a fractional row, linear between the two nearest
  // rows.
  Eigen::Vector3d MapToRow(const Eigen::Vector3d& x_h, double idepth, double row) const;

  PinholeCamera camera_;
  RectifierOptions options_;
  std::vector<Eigen::Matrix3d> A_row_f_;  // K R_row_f K⁻¹, one per image row
  std::vector<Eigen::Vector3d> b_row_f_;  // K t_row_f (zero for kRotation)
  double plane_idepth_ = 0;
  InverseDepthGrid idepth_;
  bool identity_ = false;
};

// Writes the rectified image (same size and camera) and, if `valid` is given, 1 where the source
// pixel lies inside the RS image (pixels outside are filled from the nearest border pixel so
// gradients stay small there; they must be ignored by consumers through the mask).
void RectifyImage(const ImageF& rs_image, const RowWarp& warp, ImageF* rectified,
                  std::vector<uint8_t>* valid = nullptr);

}  // namespace rsslam::rs
