// One point of LSD-SLAM's direct alignment in double precision: the warp, the residuals and
// their analytic derivatives. The trackers' vectorised float loops implement the same formulas
// (and are tested against these); the tests differentiate these against finite differences.
//
// A keyframe point p (keyframe coordinates, inverse depth D) is mapped into the other camera by
// q = R p + t (SE(3), T_f_kf) or q = s R p + t (Sim(3), S_cur_ref) and projected to pixel
// (u, v) = (fx q_x/q_z + cx, fy q_y/q_z + cy). Pose derivatives are for the left perturbation
// T' = Exp(δ) T, δ = (v, ω) (and σ for Sim(3)), as in geometry/.
#pragma once

#include <Eigen/Core>

#include "rsslam/camera/pinhole.h"
#include "rsslam/geometry/so3.h"

namespace rsslam {

struct ProjectedPoint {
  Vec3 q;                 // point in the target camera
  double iz, xn, yn;      // 1/q_z, q_x/q_z, q_y/q_z
  double u, v;            // pixel
};

inline ProjectedPoint ProjectPoint(const PinholeCamera& cam, const Vec3& q) {
  ProjectedPoint p;
  p.q = q;
  p.iz = 1.0 / q.z();
  p.xn = q.x() * p.iz;
  p.yn = q.y() * p.iz;
  p.u = cam.fx * p.xn + cam.cx;
  p.v = cam.fy * p.yn + cam.cy;
  return p;
}

// (g_u, g_v) · ∂(u, v)/∂δ for δ ∈ se(3), with (g_u, g_v) an image gradient in units per pixel.
// Written in LSD-SLAM's form with G = (fx g_u, fy g_v).
inline Eigen::Matrix<double, 1, 6> GradientTimesDPixelDPose(const PinholeCamera& cam,
                                                             const ProjectedPoint& p, double g_u,
                                                             double g_v) {
  const double gx = cam.fx * g_u, gy = cam.fy * g_v;
  Eigen::Matrix<double, 1, 6> j;
  j << p.iz * gx, p.iz * gy, -(gx * p.xn + gy * p.yn) * p.iz,
      -gx * p.xn * p.yn - gy * (1.0 + p.yn * p.yn), gx * (1.0 + p.xn * p.xn) + gy * p.xn * p.yn,
      -gx * p.yn + gy * p.xn;
  return j;
}

// ∂(u, v)/∂D: how the pixel moves with the keyframe point's inverse depth D, for q = M p/… + t
// (any linear M: rotation or scaled rotation), p = ray / D, so ∂q/∂D = −(q − t)/D.
inline Eigen::Vector2d DPixelDIdepth(const PinholeCamera& cam, const ProjectedPoint& p,
                                     const Vec3& t, double idepth) {
  return {cam.fx * (t.x() - t.z() * p.xn) * p.iz / idepth,
          cam.fy * (t.y() - t.z() * p.yn) * p.iz / idepth};
}

// What a sampler returns: value and its derivatives in units per pixel at (u, v).
struct Sample3 {
  double value = 0, d_u = 0, d_v = 0;
};

struct PhotometricTerm {
  double residual = 0;                      // eq. 2.17 with affine brightness: a I_kf + b − I_f
  double d_residual_d_idepth = 0;           // ∂r/∂D
  double variance = 0;                      // eq. 2.16: 2σ_I² + var_weight (∂r/∂D)² V
  Eigen::Matrix<double, 1, 8> jacobian;     // ∂r/∂(δ_se3, a, b)
};

// `sampler(u, v)` returns the frame's Sample3; the caller checks (u, v) is inside the image.
template <class Sampler>
PhotometricTerm EvaluatePhotometric(const PinholeCamera& cam, const Mat3& M, const Vec3& t,
                                    const Vec3& p_kf, double idepth, double idepth_var,
                                    double intensity_kf, double a, double b,
                                    double two_sigma_i_sq, double var_weight,
                                    const Sampler& sampler) {
  const ProjectedPoint pp = ProjectPoint(cam, M * p_kf + t);
  const Sample3 s = sampler(pp.u, pp.v);
  PhotometricTerm out;
  out.residual = a * intensity_kf + b - s.value;
  out.jacobian.head<6>() = -GradientTimesDPixelDPose(cam, pp, s.d_u, s.d_v);
  out.jacobian(6) = intensity_kf;
  out.jacobian(7) = 1.0;
  const Eigen::Vector2d dpix_dd = DPixelDIdepth(cam, pp, t, idepth);
  out.d_residual_d_idepth = -(s.d_u * dpix_dd.x() + s.d_v * dpix_dd.y());
  out.variance = two_sigma_i_sq + var_weight * out.d_residual_d_idepth *
                                      out.d_residual_d_idepth * idepth_var;
  return out;
}

struct DepthTerm {
  double residual = 0;                   // 1/q_z − D_cur(u, v)
  double d_residual_d_idepth = 0;        // ∂r_d/∂D_ref
  double variance = 0;                   // V_cur(u, v) + var_weight (∂r_d/∂D_ref)² V_ref
  Eigen::Matrix<double, 1, 7> jacobian;  // ∂r_d/∂(v, ω, σ) of S_cur_ref
};

// Inverse-depth residual of Sim(3) keyframe alignment (LSD-SLAM's Sim3Tracker): the warped
// point's inverse depth against the other keyframe's map. `depth_sampler(u, v)` returns
// D_cur with its pixel derivatives; `var_cur` is V_cur at (u, v).
template <class Sampler>
DepthTerm EvaluateDepth(const PinholeCamera& cam, const Mat3& sR, const Vec3& t, const Vec3& p_ref,
                        double idepth_ref, double var_ref, double var_cur, double var_weight,
                        const Sampler& depth_sampler) {
  const ProjectedPoint pp = ProjectPoint(cam, sR * p_ref + t);
  const Sample3 s = depth_sampler(pp.u, pp.v);
  DepthTerm out;
  out.residual = pp.iz - s.value;
  // ∂(1/q_z)/∂ζ with ∂q/∂ζ = [I, −[q]×, q]: row z of that is (0, 0, 1, q_y, −q_x, 0, q_z).
  const double iz2 = pp.iz * pp.iz;
  Eigen::Matrix<double, 1, 7> d_iz;
  d_iz << 0, 0, -iz2, -pp.q.y() * iz2, pp.q.x() * iz2, 0, -pp.iz;
  out.jacobian = d_iz;
  out.jacobian.head<6>() -= GradientTimesDPixelDPose(cam, pp, s.d_u, s.d_v);
  // The projection does not move with σ (scaling about the camera centre), so only 1/q_z does.
  const Eigen::Vector2d dpix_dd = DPixelDIdepth(cam, pp, t, idepth_ref);
  const double d_iz_dd = iz2 * (pp.q.z() - t.z()) / idepth_ref;
  out.d_residual_d_idepth = d_iz_dd - (s.d_u * dpix_dd.x() + s.d_v * dpix_dd.y());
  out.variance =
      var_cur + var_weight * out.d_residual_d_idepth * out.d_residual_d_idepth * var_ref;
  return out;
}

}  // namespace rsslam
