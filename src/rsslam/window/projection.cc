#include "rsslam/window/projection.h"

#include "rsslam/geometry/so3.h"

namespace rsslam::window {
namespace {

// The host side: the world point and its derivatives with respect to (ξ_h, ν_h) and ρ.
struct HostPoint {
  Vec3 X;
  Eigen::Matrix<double, 3, 12> d_host;
  Vec3 d_idepth;
};

HostPoint HostRay(const PinholeCamera& cam, const RowTimeModel& rows, const FramePose& host,
                  double u, double v, double idepth, bool jacobians) {
  const Vec3 ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
  const double tau = rows.Tau(ray.y());
  const Vec3 w = host.velocity.tail<3>();
  const Mat3 R_hr = SO3::Exp(tau * w).matrix();
  const Vec3 P_hr = ray / idepth;  // in the host row's camera
  const Vec3 RP = R_hr * P_hr;     // rotated into the first-row camera
  const Vec3 P_h = RP + tau * host.velocity.head<3>();
  HostPoint out;
  out.X = host.T_W_k * P_h;
  if (!jacobians) return out;
  const Mat3 R = host.T_W_k.rotationMatrix();
  out.d_host.block<3, 3>(0, 0) = R;
  out.d_host.block<3, 3>(0, 3) = -R * Hat(P_h);
  out.d_host.block<3, 3>(0, 6) = tau * R;
  out.d_host.block<3, 3>(0, 9) = -tau * R * Hat(RP) * SO3LeftJacobian<double>(tau * w);
  out.d_idepth = -R * R_hr * ray / (idepth * idepth);
  return out;
}

}  // namespace

Projection ProjectPoint(const PinholeCamera& cam, const RowTimeModel& rows, const FramePose& host,
                        const FramePose& target, double u, double v, double idepth, bool jacobians,
                        int iterations) {
  Projection out;
  const HostPoint hp = HostRay(cam, rows, host, u, v, idepth, jacobians);
  const SE3 T_t_W = target.T_W_k.Inverse();
  const Vec3 q0 = T_t_W * hp.X;
  if (!(q0.z() > 1e-6)) return out;
  const Vec3 vt = target.velocity.head<3>(), wt = target.velocity.tail<3>();
  double yn = q0.y() / q0.z(), tau = 0;
  Vec3 q = q0;
  Mat3 R = Mat3::Identity();
  for (int k = 0; k < iterations; ++k) {
    tau = rows.Tau(yn);
    R = SO3::Exp(-tau * wt).matrix();
    q = R * (q0 - tau * vt);
    if (!(q.z() > 1e-6)) return out;
    yn = q.y() / q.z();
  }
  const double iz = 1.0 / q.z(), xn = q.x() * iz;
  out.valid = true;
  out.pixel = {cam.fx * xn + cam.cx, cam.fy * yn + cam.cy};
  if (!jacobians) return out;
  // Normalised coordinates at a fixed row, then the row's dependence (implicit, as ProjectRs).
  Eigen::Matrix<double, 2, 3> dn_dq;
  dn_dq << iz, 0, -xn * iz, 0, iz, -yn * iz;
  const Vec3 dq_dtau = -wt.cross(q) - R * vt;
  const Eigen::Vector2d dn_dtau = dn_dq * dq_dtau;
  const double denom = 1.0 - rows.b * dn_dtau.y();
  const Eigen::Vector2d f(cam.fx, cam.fy);
  auto with_row = [&](const auto& dq) {  // dq: 3×k at a fixed row → d pixel (2×k)
    using M = Eigen::Matrix<double, 2, std::decay_t<decltype(dq)>::ColsAtCompileTime>;
    const M dn = dn_dq * dq;
    M out_n;
    out_n.row(1) = dn.row(1) / denom;
    out_n.row(0) = dn.row(0) + dn_dtau.x() * rows.b * out_n.row(1);
    return M(f.asDiagonal() * out_n);
  };
  // Target: q0 = Exp(−ξ_t) T_t_W X for the right increment ξ_t of T_W_t.
  Eigen::Matrix<double, 3, 12> dq_target;
  dq_target.block<3, 3>(0, 0) = -R;
  dq_target.block<3, 3>(0, 3) = R * Hat(q0);
  dq_target.block<3, 3>(0, 6) = -tau * R;
  dq_target.block<3, 3>(0, 9) = tau * Hat(q) * SO3LeftJacobian<double>(-tau * wt);
  out.d_target = with_row(dq_target);
  const Mat3 dq_dX = R * T_t_W.rotationMatrix();
  out.d_host = with_row(Eigen::Matrix<double, 3, 12>(dq_dX * hp.d_host));
  out.d_idepth = with_row(Eigen::Matrix<double, 3, 1>(dq_dX * hp.d_idepth));
  return out;
}

}  // namespace rsslam::window
