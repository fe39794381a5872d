// The scene's inverse depth at the rectifier's grid nodes, from a keyframe's semi-dense depth
// (the per-pixel depth of the translation model, rs/rectifier.h; thesis §3.1, eq. 3.5 with the
// plane replaced by each node's own depth).
//
// The rectifier needs the depth of the point seen at each rectified pixel, in the camera at the
// frame's first-row time t_f. The keyframe's map holds the scene's inverse depth in the keyframe
// camera; moving every estimate into the frame with T_f_kf (the predicted pose, or the tracked one
// when re-rectifying) and projecting it gives that depth wherever the keyframe saw structure:
//   p_f = T_f_kf · (K⁻¹ x_kf / ρ_kf),   node of π(p_f) ← 1 / z(p_f)
// Each node takes the median of the estimates landing nearest to it (robust to the map's stray
// estimates and, at depth edges, to a mix of surfaces). The map is semi-dense: textureless
// regions have no estimate, but there the image has no gradient either and a wrong shift costs
// nothing, so the holes are filled smoothly: ring by ring from valid neighbours (their mean),
// then the median over all nodes. Too few estimates (a new or almost empty map): no grid, and the
// rectifier uses its plane.
//
// Units: the keyframe's inverse depth is in keyframe units (normalised to mean 1 when it was made)
// and T_f_kf's translation too, so the grid is in keyframe units, as the system's motion is.
#pragma once

#include "rsslam/camera/pinhole.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/map/depth_map.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/util/option_spec.h"

namespace rsslam::rs {

struct DepthGridOptions {
  // Every this many keyframe pixels along x and y are moved (2: up to 16 estimates per node of
  // 8 px, a quarter of the cost of all).
  int sample_stride_px = 2;
  // Only estimates this certain are used (keyframe units²): the random initial depth and filled
  // holes start at 0.125 (depth/options.h) and stay valid until stereo confirms or drops them.
  float max_idepth_var = 0.001f;
  // Empty nodes take the mean of their valid 8-neighbours, ring by ring, this many times (3 rings
  // of 8 px nodes: 24 px around the map's structure); the rest the median of all valid nodes.
  int fill_rings = 3;
  // Fewer nodes with an estimate than this fraction of all: no grid (the plane instead).
  double min_valid_fraction = 0.02;
  // Node values are clamped to [median / r, median · r]: one stray estimate near the camera
  // would shift its neighbourhood by the whole readout's translation at that depth.
  double max_ratio_to_median = 4.0;
  void Check() const;  // throws InputError
  template <class V>
  void Visit(V& v) {
    v(sample_stride_px, Opt("sample_stride_px", "Keyframe pixels moved").Unit("px").Range(1, 16));
    v(max_idepth_var, Opt("max_idepth_var", "Only estimates this certain").Above(0));
    v(fill_rings, Opt("fill_rings", "Rings of empty nodes filled").Range(0, 100));
    v(min_valid_fraction, Opt("min_valid_fraction", "No grid below this node fraction").Range(0, 1));
    v(max_ratio_to_median, Opt("max_ratio_to_median", "Node values clamped to this").Min(1));
  }
};

struct DepthGridStats {
  int estimates = 0;     // keyframe estimates that landed in the frame
  int valid_nodes = 0;   // nodes with at least one estimate
  int filled_nodes = 0;  // nodes filled from neighbours
  int median_nodes = 0;  // nodes given the median
  float median_idepth = 0;
};

// The grid for the rectifier of `camera` with `grid_step_px` (RectifierOptions::grid_step_px):
// the keyframe's inverse depth (idepth_smoothed where valid) moved into the frame by T_f_kf.
// Empty when fewer than min_valid_fraction of the nodes receive an estimate.
InverseDepthGrid WarpKeyframeDepthToGrid(const DepthMap& kf_depth, const PinholeCamera& camera,
                                         const SE3& T_f_kf, int grid_step_px,
                                         const DepthGridOptions& options,
                                         DepthGridStats* stats = nullptr);

}  // namespace rsslam::rs
