#include "rsslam/tracking/motion_trend.h"

#include <Eigen/QR>
#include <cmath>

namespace rsslam {

std::optional<MotionAcceleration> FitAcceleration(const std::vector<double>& t_s,
                                                  const std::vector<SE3>& T_kf_c) {
  const int n = static_cast<int>(t_s.size());
  if (n < 4 || static_cast<int>(T_kf_c.size()) != n || !(t_s.back() - t_s.front() > 1e-3)) {
    return std::nullopt;
  }
  const SE3& T_kf_p = T_kf_c.back();
  const SO3 R_p_kf = T_kf_p.so3().Inverse();
  // Rows (1, τ, ½ τ²) against (x, φ) per frame, in p's camera.
  Eigen::MatrixXd A(n, 3);
  Eigen::MatrixXd Y(n, 6);
  for (int i = 0; i < n; ++i) {
    const double tau = t_s[i] - t_s.back();
    A.row(i) << 1.0, tau, 0.5 * tau * tau;
    Y.row(i).head<3>() =
        (R_p_kf * Vec3(T_kf_c[i].translation() - T_kf_p.translation())).transpose();
    Y.row(i).tail<3>() = (R_p_kf * T_kf_c[i].so3()).Log().transpose();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 3) return std::nullopt;
  const Eigen::MatrixXd coef = qr.solve(Y);  // 3 × 6: (y₀, y', y'') per component
  MotionAcceleration out;
  out.accel_p = coef.row(2).transpose();
  out.R_kf_p = T_kf_p.so3();
  const Eigen::MatrixXd rotation_residual = A * coef.rightCols<3>() - Y.rightCols<3>();
  out.rms_rotation_rad = std::sqrt(rotation_residual.squaredNorm() / n);
  return out;
}

}  // namespace rsslam
