// Small-baseline stereo against a raw rolling-shutter frame. Every row of the frame was exposed
// at its own pose, in the aware tracker's motion model (tracking/rs_projection.h)
//   T_kf_c(τ) = T_kf_f · [Exp(τ ω) | τ v],  τ = t_row − t_f,
// so a keyframe pixel's matches over inverse depth lie on an epipolar curve, not on a line: the
// row a candidate lands in chooses the pose that sees it.
//
// The curve is followed piecewise: the search runs along the epipolar line of one row's pose
// (stereo.h, unchanged), starting with the row the expected inverse depth projects into (a
// fixed point, as the aware tracker finds a point's row), and is repeated with the row of its
// match while that row differs from the row searched by more than RowSearchOptions::row_tolerance.
// The match kept was found on the line of (within the tolerance) the row it lies in, so its
// inverse depth and its variance (eqs. 2.18–2.21, with that row's geometry) are those of the
// row's pose. Approximation: within one search the line stays that of one row; the other
// positions of the ±max_search_px interval, which only compete for the best match, lie in other
// rows (up to max_search_px rows away on a vertical line) and are compared on the searched row's
// line, t_r · |Δrow| / H of motion from their own (sub-pixel at the presets' rates for the
// default 30 px).
//
// The keyframe may be a raw rolling-shutter image too (Keyframe::rows, map/keyframe_rows.h):
// its pixel in row y then looks along the ray of its row camera T_kf_row(τ_y) (R1, R2) and its
// inverse depth is along that ray, so the pair searched is (keyframe row camera, frame row
// camera), T_c_row = T_kf_c(τ_r')⁻¹ · T_kf_row(τ_y), and the observation's inverse depth and
// variance (eqs. 2.18–2.21: the epipolar direction, the parallax, the geometric error) are those
// of that pair. The 5-sample SSD's keyframe samples, ±2 px along the line, are read from rows
// up to 2 rows away at the searched row's pose (2 t_r / H of motion, negligible).
#pragma once

#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/depth/stereo.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/map/keyframe_rows.h"

namespace rsslam::depth {

// The frame's motion over its readout: pose at the first-row time t_f and the constant velocity
// ν = (v, ω) per second in first-row camera coordinates (v in keyframe units), as the aware
// tracker estimates them (RsTrackingResult).
struct RowMotion {
  SE3 T_kf_f;
  Vec6 velocity = Vec6::Zero();
  RollingShutterTiming timing;
};

// StereoGeometry of every row of the frame (level 0), computed once per frame, and of the
// keyframe's row cameras when it is a raw rolling-shutter keyframe.
class RowStereoGeometry {
 public:
  static RowStereoGeometry Make(const PinholeCamera& camera, const RowMotion& motion,
                                const KeyframeRowMotion& keyframe_rows = {},
                                const StereoBrightness& brightness = {});

  int height() const { return static_cast<int>(rows_.size()); }
  // The frame row's geometry against the keyframe's first-row camera.
  const StereoGeometry& row(int r) const { return rows_[r]; }
  // Keyframe row y's camera against frame row r's: row(r) for a global-shutter keyframe, else
  // composed with T_kf_row(τ_y): K R K⁻¹ = (K R_c K⁻¹)(K R_y K⁻¹), K t = (K R_c K⁻¹) K t_y + K t_c,
  // and the frame centre in the row camera R_yᵀ (c − t_y).
  StereoGeometry For(int kf_row, int r) const {
    if (!kf_moving_) return rows_[r];
    const StereoGeometry& f = rows_[r];
    const KeyframeRowCamera& k = kf_rows_[kf_row];
    StereoGeometry g = f;
    g.KRKinv = f.KRKinv * k.KRKinv;
    g.Kt = f.KRKinv * k.Kt + f.Kt;
    g.c_kf = k.Rt * (f.c_kf - k.t);
    return g;
  }

  // The frame row keyframe pixel (x, y) at inverse depth d lands in (the fixed point of
  // row ↦ the row of its pose's projection, clamped to the image; a few steps suffice as the
  // map contracts by the rows the image moves per row of readout, ≈ 0.1).
  int RowOf(int x, int y, float d) const;

  // False when every frame row has the first row's pose (no velocity or a global shutter).
  bool moving() const { return moving_; }
  // True when the keyframe's rows have their own poses.
  bool keyframe_moving() const { return kf_moving_; }

 private:
  struct KeyframeRowCamera {
    Eigen::Matrix3f KRKinv, Rt;  // K R_y K⁻¹ and R_yᵀ of T_kf_row(τ_y) = [R_y | t_y]
    Eigen::Vector3f Kt, t;       // K t_y and t_y
  };
  std::vector<StereoGeometry> rows_;
  std::vector<KeyframeRowCamera> kf_rows_;  // per keyframe row (keyframe_moving only)
  bool moving_ = false, kf_moving_ = false;
};

// SearchEpipolar (stereo.h) with the pose of the row of the match; *searches (may be null) gets
// the number of line searches run.
StereoStatus SearchEpipolarRows(const ImageF& kf_image, float gx, float gy,
                                const ImageF& frame_image, const RowStereoGeometry& geo, int x,
                                int y, float d_min, float d_max, float d_ref,
                                const StereoOptions& options, StereoObservation* obs,
                                int* searches);

}  // namespace rsslam::depth
