// What the trackers' fused per-point passes (SE3Tracker, Sim3Tracker, RsSE3Tracker) read besides
// their warp: the reference level's points, the frame level's samples, its intrinsics and the
// photometric model of eqs. 2.16–2.17, as floats. Each tracker's kernel-input struct derives from
// it and adds its own warp (a pose, a similarity, a row-time polynomial) and brightness model.
#pragma once

#include "rsslam/geometry/so3.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_reference.h"

namespace rsslam {

struct PointKernelInputs {
  const float *x, *y, *z, *var, *intensity;  // reference SoA (z = 1/D), padded to lanes
  int n;                                     // reference points
  const float* igg;                          // frame (I, gx, gy, 0) per pixel
  int width;
  float fx, fy, cx, cy;
  float u_max, v_max;  // a bilinear sample needs u < width − 2 (and 1 < u), v likewise
  float two_sigma_i_sq, var_weight, huber_k;
  float diff_c, diff_g;  // "good": r² < diff_c + diff_g |∇I|²
};

// `o` is any tracker's options with the photometric fields of SE3Tracker::Options
// (two_sigma_i_sq, var_weight, huber_k, max_diff_constant, max_diff_grad_mult).
template <class PhotometricOptions>
void SetPointKernelInputs(const TrackingReferenceLevel& ref, const TrackingFrameLevel& frame,
                          const PhotometricOptions& o, PointKernelInputs* in) {
  in->x = ref.x.data();
  in->y = ref.y.data();
  in->z = ref.z.data();
  in->var = ref.idepth_var.data();
  in->intensity = ref.intensity.data();
  in->n = ref.num_points;
  in->igg = frame.igg.data();
  in->width = frame.width;
  in->fx = static_cast<float>(frame.camera.fx);
  in->fy = static_cast<float>(frame.camera.fy);
  in->cx = static_cast<float>(frame.camera.cx);
  in->cy = static_cast<float>(frame.camera.cy);
  in->u_max = frame.width - 2.0f;
  in->v_max = frame.height - 2.0f;
  in->two_sigma_i_sq = static_cast<float>(o.weights.two_sigma_i_sq);
  in->var_weight = static_cast<float>(o.weights.var_weight);
  in->huber_k = static_cast<float>(o.weights.huber_k);
  in->diff_c = static_cast<float>(o.weights.max_diff_constant);
  in->diff_g = static_cast<float>(o.weights.max_diff_grad_mult);
}

// A linear map and offset (a rotation or a scaled rotation, a translation) as the kernels' floats.
inline void ToFloatWarp(const Mat3& M, const Vec3& t, float M_out[3][3], float t_out[3]) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) M_out[r][c] = static_cast<float>(M(r, c));
    t_out[r] = static_cast<float>(t(r));
  }
}

}  // namespace rsslam
