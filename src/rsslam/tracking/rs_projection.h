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

// `iterations` fixed-point steps from the zero-motion projection's row.
inline RsProjectedPoint ProjectRs(const SE3& T_f_kf, const Vec3& v, const Vec3& w,
                                  const RowTimeModel& rows, const Vec3& p_kf, int iterations = 6) {
  const Vec3 q0 = T_f_kf * p_kf;
  RsProjectedPoint out;
  double yn = q0.y() / q0.z();
  Vec3 q = q0;
  Mat3 R = Mat3::Identity();
  double tau = 0;
  for (int k = 0; k < iterations; ++k) {
    tau = rows.Tau(yn);
    R = SO3::Exp(-tau * w).matrix();
    q = R * (q0 - tau * v);
    yn = q.y() / q.z();
  }
  out.q = q;
  out.iz = 1.0 / q.z();
  out.xn = q.x() * out.iz;
  out.yn = q.y() * out.iz;
  out.tau = tau;
  out.R_c_f = R;
  out.t_c_kf = R * (T_f_kf.translation() - tau * v);
  Eigen::Matrix<double, 2, 3> dn_dq;
  dn_dq << out.iz, 0, -out.xn * out.iz, 0, out.iz, -out.yn * out.iz;
  Eigen::Matrix<double, 3, 12> dq;
  dq.block<3, 3>(0, 0) = R;
  dq.block<3, 3>(0, 3) = -R * Hat(q0);
  dq.block<3, 3>(0, 6) = -tau * R;
  dq.block<3, 3>(0, 9) = tau * Hat(q) * SO3LeftJacobian<double>(-tau * w);
  const Vec3 dq_dtau = -w.cross(q) - R * v;
  const Eigen::Matrix<double, 2, 12> dn = dn_dq * dq;
  const Eigen::Vector2d dn_dtau = dn_dq * dq_dtau;
  const double denom = 1.0 - rows.b * dn_dtau.y();
  out.d_n_d_theta.row(1) = dn.row(1) / denom;
  out.d_n_d_theta.row(0) = dn.row(0) + dn_dtau.x() * rows.b * out.d_n_d_theta.row(1);
  return out;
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

// The motion between two frames' middle-of-readout poses: frames f and n (first rows Δt apart,
// t_n > t_f), each with its tracked first-row pose T_ref_· and velocity ν_· in the model above.
// The middle row (τ = t_r / 2) is where a tracked pose and velocity are determined together (a
// velocity error moves the first-row pose by about the error times t_r / 2), so the velocity is
// taken between the two middle-row poses, ν = ((T_mid_f⁻¹ T_mid_n).t / Δt, Log(R) / Δt), and
// f's first-row pose is moved so that its middle row keeps its pose under ν. For a constant
// twist the rotation is exact; the translation is off by the model's second order (about
// |ω| Δt / 2 of |v|).
struct MidReadoutMotion {
  SE3 T_ref_f;  // frame f's first-row pose under `velocity`
  Vec6 velocity;
};
inline MidReadoutMotion MidReadoutVelocity(const SE3& T_ref_f, const Vec6& nu_f, const SE3& T_ref_n,
                                           const Vec6& nu_n, double dt_s, double readout_s) {
  const double tau_mid = 0.5 * readout_s;
  const SE3 T_ref_mid_f = PoseAtRowTime(T_ref_f, nu_f, tau_mid);
  const SE3 T_mid_f_mid_n = T_ref_mid_f.Inverse() * PoseAtRowTime(T_ref_n, nu_n, tau_mid);
  MidReadoutMotion out;
  out.velocity << T_mid_f_mid_n.translation() / dt_s, T_mid_f_mid_n.so3().Log() / dt_s;
  out.T_ref_f = T_ref_mid_f * PoseAtRowTime(SE3(), out.velocity, tau_mid).Inverse();
  return out;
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

// The same with the trend of the motion (RsSE3Tracker::Options::motion_prior_trend): ν_af =
// VelocityFromAnchor(T_a_kf, Δt_a, T_f_kf) is the mean velocity over [t_f − Δt_a, t_f], which
// under constant acceleration is the velocity at its middle, t_f − Δt_a/2; the mean velocity over
// an earlier interval [t_f − Δt_b, t_f − Δt_a], ν_ba = VelocityBetween(b → a) in a's camera,
// describes t_f − Δt_b/2 after rotating it into f's camera (R_f_a = R_f_kf R_kf_a). The line
// through both, at t_f + t*, is
//   ν_tgt = ν_af + κ (ν_af − R_f_a ν_ba),  κ = gain (t* + Δt_a/2) / (Δt_b/2)
// (gain 1: the linear extrapolation; less damps it). With R_f_a' = Exp(φ) R_f_a,
//   ∂ν_tgt/∂δ = (1 + κ) ∂ν_af/∂δ + κ [0, [R_f_a v_ba]×; 0, [R_f_a ω_ba]×].
inline AnchoredVelocity TrendVelocityFromAnchors(const SE3& T_a_kf, double dt_a_s,
                                                 const SE3& T_b_kf, double dt_b_s, double target_s,
                                                 double gain, const SE3& T_f_kf) {
  AnchoredVelocity out = VelocityFromAnchor(T_a_kf, dt_a_s, T_f_kf);
  const Vec6 nu_ba = VelocityBetween(-dt_b_s, T_b_kf.Inverse(), -dt_a_s, T_a_kf.Inverse());
  const SO3 R_f_a = T_f_kf.so3() * T_a_kf.so3().Inverse();
  const Vec3 v_ba = R_f_a * Vec3(nu_ba.head<3>()), w_ba = R_f_a * Vec3(nu_ba.tail<3>());
  const double kappa = gain * (target_s + 0.5 * dt_a_s) / (0.5 * dt_b_s);
  out.nu.head<3>() += kappa * (out.nu.head<3>() - v_ba);
  out.nu.tail<3>() += kappa * (out.nu.tail<3>() - w_ba);
  out.d_nu_d_delta *= 1.0 + kappa;
  out.d_nu_d_delta.block<3, 3>(0, 3) += kappa * Hat(v_ba);
  out.d_nu_d_delta.block<3, 3>(3, 3) += kappa * Hat(w_ba);
  return out;
}

// The trend from a fitted acceleration instead (motion_trend.h, FitAcceleration; RsMotionAnchor's
// accel_*): the mean velocity since a describes t_f − Δt_a/2, and the acceleration (a, α),
// fitted in the camera of an earlier frame p and rotated into f's (R_f_p = R_f_kf R_kf_p),
// carries it to t_f + t*:
//   ν_tgt = ν_af + g (t* + Δt_a/2) R_f_p (a, α)
// (gain g 1: exact under constant acceleration). Only ν_af depends on f's translation; with
// R_f_p' = Exp(φ) R_f_p,  ∂ν_tgt/∂δ = ∂ν_af/∂δ − g (t* + Δt_a/2) [0, [R_f_p a]×; 0, [R_f_p α]×].
inline AnchoredVelocity FittedTrendVelocity(const SE3& T_a_kf, double dt_a_s, const Vec6& accel_p,
                                            const SO3& R_kf_p, double target_s, double gain,
                                            const SE3& T_f_kf) {
  AnchoredVelocity out = VelocityFromAnchor(T_a_kf, dt_a_s, T_f_kf);
  const SO3 R_f_p = T_f_kf.so3() * R_kf_p;
  const double lever = gain * (target_s + 0.5 * dt_a_s);
  const Vec3 a = R_f_p * Vec3(accel_p.head<3>()), alpha = R_f_p * Vec3(accel_p.tail<3>());
  out.nu.head<3>() += lever * a;
  out.nu.tail<3>() += lever * alpha;
  out.d_nu_d_delta.block<3, 3>(0, 3) -= lever * Hat(a);
  out.d_nu_d_delta.block<3, 3>(3, 3) -= lever * Hat(alpha);
  return out;
}

}  // namespace rsslam
