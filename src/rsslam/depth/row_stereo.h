// Small-baseline stereo against a raw rolling-shutter frame. Every row of the frame was exposed
// at its own pose, in the aware tracker's motion model (tracking/rs_projection.h)
//   T_kf_c(τ) = T_kf_f · [Exp(τ ω) | τ v],  τ = t_row − t_f,
// so a keyframe pixel's matches over inverse depth lie on an epipolar curve, not on a line: the
// row a candidate lands in chooses the pose that sees it.
//
// The curve is followed piecewise: the search runs along the epipolar line of one row's pose
// (stereo.h, unchanged), starting with the row the expected inverse depth projects into (a
// fixed point, as the aware tracker finds a point's row), and is repeated with the row of its
// match while that row differs from the row searched by more than StereoOptions::row_tolerance.
// The match kept was found on the line of (within the tolerance) the row it lies in, so its
// inverse depth and its variance (eqs. 2.18–2.21, with that row's geometry) are those of the
// row's pose. Approximation: within one search the line stays that of one row; the other
// positions of the ±max_search_px interval, which only compete for the best match, lie in other
// rows (up to max_search_px rows away on a vertical line) and are compared on the searched row's
// line, t_r · |Δrow| / H of motion from their own (sub-pixel at the presets' rates for the
// default 30 px).
#pragma once

#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/depth/stereo.h"
#include "rsslam/geometry/se3.h"

namespace rsslam::depth {

// The frame's motion over its readout: pose at the first-row time t_f and the constant velocity
// ν = (v, ω) per second in first-row camera coordinates (v in keyframe units), as the aware
// tracker estimates them (RsTrackingResult).
struct RowMotion {
  SE3 T_kf_f;
  Vec6 velocity = Vec6::Zero();
  RollingShutterTiming timing;
};

// StereoGeometry of every row of the frame (level 0), computed once per frame.
class RowStereoGeometry {
 public:
  static RowStereoGeometry Make(const PinholeCamera& camera, const RowMotion& motion);

  int height() const { return static_cast<int>(rows_.size()); }
  const StereoGeometry& row(int r) const { return rows_[r]; }

  // The frame row keyframe pixel (x, y) at inverse depth d lands in (the fixed point of
  // row ↦ the row of its pose's projection, clamped to the image; a few steps suffice as the
  // map contracts by the rows the image moves per row of readout, ≈ 0.1).
  int RowOf(int x, int y, float d) const;

  // False when every row has the first row's pose (no velocity or a global shutter).
  bool moving() const { return moving_; }

 private:
  std::vector<StereoGeometry> rows_;
  bool moving_ = false;
};

// SearchEpipolar (stereo.h) with the pose of the row of the match; *searches (may be null) gets
// the number of line searches run.
StereoStatus SearchEpipolarRows(const ImageF& kf_image, float gx, float gy,
                                const ImageF& frame_image, const RowStereoGeometry& geo, int x,
                                int y, float d_min, float d_max, float d_ref,
                                const StereoOptions& options, StereoObservation* obs,
                                int* searches);

}  // namespace rsslam::depth
