#include "rsslam/window/projection.h"

#include <cmath>

#include "rsslam/geometry/so3.h"
#include "rsslam/tracking/rs_projection.h"

namespace rsslam::window {

HostPoint HostRay(const PinholeCamera& cam, const RowTimeModel& rows, const FramePose& host,
                  double u, double v, double idepth, Derivatives derivatives) {
  const Vec3 ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
  const double tau = rows.Tau(ray.y());
  const Vec3 w = host.velocity.tail<3>();
  const Mat3 R_hr = SO3::Exp(tau * w).matrix();
  const Vec3 P_hr = ray / idepth;  // in the host row's camera
  const Vec3 RP = R_hr * P_hr;     // rotated into the first-row camera
  const Vec3 P_h = RP + tau * host.velocity.head<3>();
  HostPoint out;
  out.X = host.T_W_k * P_h;
  if (derivatives == Derivatives::kNone) return out;
  const Mat3 R = host.T_W_k.rotationMatrix();
  out.d_host.block<3, 3>(0, 0) = R;
  out.d_host.block<3, 3>(0, 3) = -R * Hat(P_h);
  if (derivatives == Derivatives::kPoseVelocity) {
    out.d_host.block<3, 3>(0, 6) = tau * R;
    out.d_host.block<3, 3>(0, 9) = -tau * R * Hat(RP) * SO3LeftJacobian<double>(tau * w);
  } else {
    out.d_host.rightCols<6>().setZero();
  }
  out.d_idepth = -R * R_hr * ray / (idepth * idepth);
  return out;
}

Projection ProjectPoint(const PinholeCamera& cam, const RowTimeModel& rows, const FramePose& host,
                        const FramePose& target, double u, double v, double idepth, bool jacobians,
                        int iterations, double tau_start) {
  const Derivatives d = jacobians ? Derivatives::kPoseVelocity : Derivatives::kNone;
  return ProjectHostPoint(cam, rows, HostRay(cam, rows, host, u, v, idepth, d), target, d,
                          iterations, tau_start);
}

Projection ProjectHostPoint(const PinholeCamera& cam, const RowTimeModel& rows, const HostPoint& hp,
                            const TargetPose& target, Derivatives derivatives, int iterations,
                            double tau_start, const Mat3* R_start) {
  const bool jacobians = derivatives != Derivatives::kNone;
  Projection out;
  const Vec3 X_t = target.T_t_W * hp.X;  // in the target's first-row camera
  if (!(X_t.z() > 1e-6)) return out;
  // The target side is the tracker's projection with the world as its keyframe. Global shutter
  // (no row times) needs no fixed point, a target without motion one step (for its row time).
  const bool rows_move = rows.a != 0 || rows.b != 0;
  const Vec6& velocity = target.pose.velocity;
  const int steps = !rows_move ? 0 : velocity.isZero() ? 1 : iterations;
  const RsProjectedPoint q = ProjectRsFromFirstRow(
      X_t, target.T_t_W.translation(), velocity.head<3>(), velocity.tail<3>(), rows, steps,
      jacobians, tau_start, R_start, derivatives == Derivatives::kPoseVelocity);
  if (!(q.q.z() > 1e-6)) return out;
  out.valid = true;
  out.pixel = {cam.fx * q.xn + cam.cx, cam.fy * q.yn + cam.cy};
  out.tau_target = q.tau;
  out.R_target = q.R_c_f;
  if (!jacobians) return out;
  const Eigen::DiagonalMatrix<double, 2> f(cam.fx, cam.fy);
  // ProjectRs perturbs T_t_W on the left, Exp(δ) T_t_W: the right increment ξ of T_W_t is δ = −ξ,
  // and a move of the world point acts as δ's translation rotated into the target, R_t_W dX.
  out.d_target.leftCols<6>() = -(f * q.d_n_d_theta.leftCols<6>());
  out.d_target.rightCols<6>() = f * q.d_n_d_theta.rightCols<6>();
  const Eigen::Matrix<double, 2, 3> d_X = f * q.d_n_d_theta.leftCols<3>() * target.R_t_W;
  out.d_host = d_X * hp.d_host;
  out.d_idepth = d_X * hp.d_idepth;
  return out;
}

}  // namespace rsslam::window
