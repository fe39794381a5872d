// Small-baseline stereo for one keyframe pixel: search along the epipolar line in a later frame
// (5-sample SSD, sub-pixel refinement, rejection tests) and the observation's inverse-depth
// variance (eqs. 2.18–2.21). Pixels are independent: callers may run rows in any order.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "rsslam/camera/pinhole.h"
#include "rsslam/depth/options.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/image/image.h"

namespace rsslam::depth {

// The frame's brightness against the keyframe's, frame ≈ gain · keyframe + offset (the tracker's
// affine estimate, AffineBrightness): the SSD compares the keyframe's samples mapped so. Without
// it an exposure change leaves no match under StereoOptions::max_ssd and the keyframe stops
// gaining depth while tracking (which estimates the affine pair) still follows.
struct StereoBrightness {
  float gain = 1.0f;
  float offset = 0.0f;  // grey levels
};

// What the keyframe–frame pair contributes to every pixel's search, computed once per frame.
// With p = (x, y, 1) and inverse depth d, the frame pixel is π(A + d b): A = K R K⁻¹ p, b = K t.
struct StereoGeometry {
  Eigen::Matrix3f KRKinv;
  Eigen::Vector3f Kt;
  Eigen::Vector3f c_kf;  // frame's optical centre in keyframe coordinates (keyframe units)
  float fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  StereoBrightness brightness;
  static StereoGeometry Make(const PinholeCamera& camera, const SE3& T_f_kf);
};

enum class StereoStatus : int8_t {
  kOk,
  kNotUsable,   // geometry unsuited (gradient ∥ line, no parallax, scale change): no information
  kOutOfImage,  // the line or the samples leave an image: no information
  kNoMatch,     // best SSD above the threshold: evidence against the prior
  kAmbiguous,   // second best too close to the best: no information
};

struct StereoObservation {
  float idepth = 0, var = 0;
  float ssd = 0;             // at the sub-pixel minimum
  float line_length_px = 0;  // of the searched interval, before cropping or padding
  float u = 0, v = 0;        // frame pixel of the match (level 0)
};

// Searches keyframe pixel (x, y) (gradient gx, gy) for inverse depths in [d_min, d_max]; d_ref is
// the expected inverse depth (prior or keyframe mean), used for the parallax and scale tests.
StereoStatus SearchEpipolar(const ImageF& kf_image, float gx, float gy, const ImageF& frame_image,
                            const StereoGeometry& geo, int x, int y, float d_min, float d_max,
                            float d_ref, const StereoOptions& options, StereoObservation* obs);

}  // namespace rsslam::depth
