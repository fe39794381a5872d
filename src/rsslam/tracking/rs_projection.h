// Rolling-shutter projection of a keyframe point (Kim, Cadena & Reid 2016; Schubert et al. 2018):
// the point is seen by the camera of the row it lands in, so its pixel depends on itself.
//
// Motion model over one frame (the same as rs/motion.h's two-anchor interpolation: SLERP on
// rotation, a straight line on the camera centre): with T_kf_f the pose at the first-row time
// t_f and the velocity ν = (v, ω) in first-row camera coordinates, per second,
//   T_kf_c(τ) = T_kf_f · [Exp(τ ω) | τ v],  τ = t_row − t_f.
// A keyframe point p is, in the camera of time τ,
//   q(τ) = Exp(−τ ω) (q₀ − τ v),  q₀ = T_f_kf p.
// The row time is linear in the normalised image coordinate y_n = q_y / q_z (eq. 3.4 with the
// level-0 row fy y_n + cy): τ = a + b y_n. The pixel is the fixed point y_n = π_y(q(a + b y_n)),
// found by iteration: it contracts with factor |b ∂y_n/∂τ| (the rows the image moves per row of
// readout: ≈ 0.1 at 200°/s with t_r = 30 ms), so from the zero-motion row three steps are within
// 0.02 px and six within 1e-3 px at that rate (tested).
//
// Parameters θ = (δ, δv, δω): the left perturbation T_f_kf' = Exp(δ) T_f_kf (as SE3Tracker) and
// additive velocity increments. Implicit differentiation of the fixed point gives
//   dy_n/dθ = ∂y_n/∂θ / (1 − b ∂y_n/∂τ),   dx_n/dθ = ∂x_n/∂θ + ∂x_n/∂τ · b · dy_n/dθ,
// with, at fixed τ,
//   ∂q/∂δ = Exp(−τω) [I, −[q₀]×],  ∂q/∂v = −τ Exp(−τω),  ∂q/∂ω = τ [q]× J_l(−τω),
//   ∂q/∂τ = −ω × q − Exp(−τω) v.
// This header is the double-precision reference (tests differentiate it); the tracker's float
// pass (rs_se3_kernel.inc) evaluates the same formulas, the row's point as a polynomial in τ.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/geometry/so3.h"
#include "rsslam/map/keyframe_rows.h"

namespace rsslam {

// RowTimeModel (τ = a + b y_n) and PoseAtRowTime are map/keyframe_rows.h's: a raw keyframe's rows
// follow the same model.

struct RsProjectedPoint {
  Vec3 q;  // point in the camera of its row
  double iz = 0, xn = 0, yn = 0;
  double tau = 0;  // row time − first-row time, seconds
  Mat3 R_c_f;      // Exp(−τ ω): first-row camera → row camera
  Vec3 t_c_kf;     // translation of the row camera's T_c_kf (for eq. 2.16's ∂r/∂D)
  // d(x_n, y_n)/dθ, θ = (δ, v, ω) as above, the row dependence included.
  Eigen::Matrix<double, 2, 12> d_n_d_theta;
};

// `iterations` fixed-point steps from the zero-motion projection's row, or the first from
// `tau_start` (a neighbouring pixel's row time: fewer steps then reach the same accuracy), whose
// rotation Exp(−τ_start ω) `R_start` gives when the caller has it (its R_c_f);
// `jacobians` false leaves d_n_d_theta unset, `velocity_jacobians` false its velocity columns
// (zero). The point is given as q₀ = T_f_kf p and with T_f_kf's translation, for a caller that
// has them (ProjectRs below computes them).
inline RsProjectedPoint ProjectRsFromFirstRow(const Vec3& q0, const Vec3& t_f_kf, const Vec3& v,
                                              const Vec3& w, const RowTimeModel& rows,
                                              int iterations, bool jacobians, double tau_start,
                                              const Mat3* R_start, bool velocity_jacobians = true) {
  RsProjectedPoint out;
  double yn = q0.y() / q0.z();
  Vec3 q = q0;
  Mat3 R = Mat3::Identity();
  double tau = 0;
  for (int k = 0; k < iterations; ++k) {
    const bool start = k == 0 && std::isfinite(tau_start);
    tau = start ? tau_start : rows.Tau(yn);
    R = start && R_start ? *R_start : SO3::Exp(-tau * w).matrix();
    q = R * (q0 - tau * v);
    yn = q.y() / q.z();
  }
  out.q = q;
  out.iz = 1.0 / q.z();
  out.xn = q.x() * out.iz;
  out.yn = q.y() * out.iz;
  out.tau = tau;
  out.R_c_f = R;
  out.t_c_kf = R * (t_f_kf - tau * v);
  if (!jacobians) return out;
  Eigen::Matrix<double, 2, 3> dn_dq;
  dn_dq << out.iz, 0, -out.xn * out.iz, 0, out.iz, -out.yn * out.iz;
  Eigen::Matrix<double, 3, 12> dq;
  dq.block<3, 3>(0, 0) = R;
  dq.block<3, 3>(0, 3) = -R * Hat(q0);
  if (velocity_jacobians) {
    dq.block<3, 3>(0, 6) = -tau * R;
    dq.block<3, 3>(0, 9) = tau * Hat(q) * SO3LeftJacobian<double>(-tau * w);
  } else {
    dq.rightCols<6>().setZero();
  }
  const Vec3 dq_dtau = -w.cross(q) - R * v;
  const Eigen::Matrix<double, 2, 12> dn = dn_dq * dq;
  const Eigen::Vector2d dn_dtau = dn_dq * dq_dtau;
  const double denom = 1.0 - rows.b * dn_dtau.y();
  out.d_n_d_theta.row(1) = dn.row(1) / denom;
  out.d_n_d_theta.row(0) = dn.row(0) + dn_dtau.x() * rows.b * out.d_n_d_theta.row(1);
  return out;
}

// ProjectRsFromFirstRow of keyframe point p_kf.
inline RsProjectedPoint ProjectRs(const SE3& T_f_kf, const Vec3& v, const Vec3& w,
                                  const RowTimeModel& rows, const Vec3& p_kf, int iterations = 6,
                                  bool jacobians = true,
                                  double tau_start = std::numeric_limits<double>::quiet_NaN(),
                                  const Mat3* R_start = nullptr) {
  return ProjectRsFromFirstRow(T_f_kf * p_kf, T_f_kf.translation(), v, w, rows, iterations,
                               jacobians, tau_start, R_start);
}

// The velocity ν = (v, ω) per second, in the later camera's coordinates, of a constant motion
// from pose T_ref_a at t_a to T_ref_b at t_b (t_b > t_a), in the model above: ω from the relative
// rotation, v the centre displacement over the interval, expressed in camera b (which the model
// keeps fixed over the next readout).
inline Vec6 VelocityBetween(double t_a_s, const SE3& T_ref_a, double t_b_s, const SE3& T_ref_b) {
  const double dt = t_b_s - t_a_s;
  const SE3 T_a_b = T_ref_a.Inverse() * T_ref_b;
  Vec6 nu;
  nu.head<3>() = T_a_b.so3().Inverse() * T_a_b.translation() / dt;
  nu.tail<3>() = T_a_b.so3().Log() / dt;
  return nu;
}

// The constant-velocity model's velocity of frame f as a function of its pose: the motion from
// an earlier tracked frame a, Δt before f's first row, continued over f's readout,
// ν_cv = VelocityBetween(t_f − Δt, T_kf_a, t_f, T_f_kf⁻¹), with its derivative with respect to the
// tracker's left perturbation T_f_kf' = Exp(δ) T_f_kf (δ = (ρ, φ), translation first). With
// T_a_f = T_a_kf T_f_kf⁻¹ = [R | t] the perturbation is T_a_f' = T_a_f Exp(−δ), so to first order
// R' = R Exp(−φ), t' = t − R ρ, and
//   v = R'ᵀ t' / Δt:      ∂v/∂ρ = −I / Δt,  ∂v/∂φ = −[Rᵀ t]× / Δt,
//   ω = Log(R') / Δt:     ∂ω/∂ρ = 0,        ∂ω/∂φ = −J_r⁻¹(Log R) / Δt.
struct AnchoredVelocity {
  Vec6 nu;            // (v, ω) per second in f's first-row camera
  Mat6 d_nu_d_delta;  // ∂ν_cv/∂δ
};
inline AnchoredVelocity VelocityFromAnchor(const SE3& T_a_kf, double dt_s, const SE3& T_f_kf) {
  const SE3 T_a_f = T_a_kf * T_f_kf.Inverse();
  const Vec3 theta = T_a_f.so3().Log();
  const Vec3 u = T_a_f.so3().Inverse() * T_a_f.translation();
  AnchoredVelocity out;
  out.nu << u / dt_s, theta / dt_s;
  out.d_nu_d_delta.setZero();
  out.d_nu_d_delta.block<3, 3>(0, 0) = -Mat3::Identity() / dt_s;
  out.d_nu_d_delta.block<3, 3>(0, 3) = -Hat(u) / dt_s;
  out.d_nu_d_delta.block<3, 3>(3, 3) = -SO3LeftJacobianInverse<double>(-theta) / dt_s;
  return out;
}

}  // namespace rsslam
