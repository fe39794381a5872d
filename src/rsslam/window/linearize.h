// The photometric energy of the window and its normal equations (DSO's, with the rolling shutter in
// every residual): for a point p hosted in keyframe h with inverse depth ρ and each target t,
//   E_pt = Σ_{q ∈ pattern} w_q ‖(I_t[q'] − b_t) − e^(a_t − a_h) (I_h[q] − b_h)‖_Huber,
// q' the projection of host pixel q at ρ (projection.h), w_q the host gradient's weight; plus each
// point's prior towards the depth filter's estimate. The geometric Jacobian of a pattern is its
// centre's (DSO); frames under the marginalisation prior are differentiated at their first
// estimate (WindowFrame::fej).
#pragma once

#include <cstdint>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/map/keyframe_rows.h"
#include "rsslam/window/frame.h"
#include "rsslam/window/normal_equations.h"
#include "rsslam/window/options.h"
#include "rsslam/window/projection.h"

namespace rsslam::window {

struct WindowGeometry {
  PinholeCamera camera;
  RowTimeModel rows;  // zero for global shutter
};

// One pattern pixel's residual r = (I_t[q'] − b_t) − e^(a_t − a_h) (I_h[q] − b_h), its energy
// (gradient weight × Huber) and IRLS weight.
struct PixelResidual {
  double r = 0, energy = 0, weight = 0;
  double gx = 0, gy = 0;  // the target's gradient at the projection
  double host = 0;        // e^(a_t − a_h) (I_h[q] − b_h)
};

// The same with its Jacobian rows (host, target, inverse depth).
struct PatternResidual : PixelResidual {
  VecF J_h = VecF::Zero(), J_t = VecF::Zero();
  double J_d = 0;
};

// Point p's pattern seen in frame t; false when it leaves the target image or camera. The
// geometric Jacobian is the pattern centre's for every pixel (DSO: a few % off at the pattern's
// edge), exact for the centre (kPattern[4]).
bool EvaluatePattern(const WindowGeometry& geometry, const WindowOptions& options,
                     const WindowPoint& p, const WindowFrame& host, const WindowFrame& target,
                     bool jacobians, PatternResidual out[kPatternSize]);

// The observations of every point: bit t of active[p] says whether point p's observation in
// frame t counts. Outliers (mean pattern energy above WindowOptions::outlier_energy) and
// observations outside the target image are left out.
// The target pixels of point p's pattern, given its centre's projection: the warp's local affine
// map at the centre (its columns from the two neighbouring host pixels) moves each pixel, which
// 2 projections give instead of 7 (the warp's curvature over ±2 px is what it leaves out).
bool PatternPixels(const WindowGeometry& geometry, const WindowPoint& p, const WindowFrame& host,
                   const WindowFrame& target, const Projection& centre,
                   Eigen::Vector2d out[kPatternSize]);

// The same residuals without their Jacobian rows; with `jac`, the centre's projection Jacobians
// (at the first estimates for frames under the prior) that every pixel's row is made from.
bool EvaluatePatternResiduals(const WindowGeometry& geometry, const WindowOptions& options,
                              const WindowPoint& p, const WindowFrame& host,
                              const WindowFrame& target, Projection* jac,
                              PixelResidual out[kPatternSize]);

std::vector<uint64_t> ActiveObservations(const std::vector<WindowFrame>& frames,
                                         const std::vector<WindowPoint>& points,
                                         const WindowGeometry& geometry,
                                         const WindowOptions& options);

// The photometric and depth-prior energy of the active observations; with `ne` (Reset for the
// frames) also their normal equations, one PointBlock per point.
double PhotometricEnergy(const std::vector<WindowFrame>& frames,
                         const std::vector<WindowPoint>& points,
                         const std::vector<uint64_t>& active, const WindowGeometry& geometry,
                         const WindowOptions& options, NormalEquations* ne);

// ActiveObservations and PhotometricEnergy with `ne` (Reset for the frames) in one pass: the
// active observations into `active`, their energy returned and their normal equations in `ne`.
double SelectAndLinearize(const std::vector<WindowFrame>& frames,
                          const std::vector<WindowPoint>& points, const WindowGeometry& geometry,
                          const WindowOptions& options, std::vector<uint64_t>* active,
                          NormalEquations* ne);

}  // namespace rsslam::window
