// SO(3): rotations stored as unit quaternions, templated on the scalar so Ceres' Jets can flow
// through (the pose graph uses automatic differentiation).
//
// Tangent vectors are rotation vectors ω (axis × angle, radians). Exp/Log are exact and stable
// near 0 (Taylor branches) and near π (Log goes through atan2 of the quaternion).
// Perturbations are on the left unless a name says otherwise: R' = Exp(δ) R.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace rsslam {

template <typename T>
using Vec3T = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3T = Eigen::Matrix<T, 3, 3>;
using Vec3 = Vec3T<double>;
using Mat3 = Mat3T<double>;

// Skew-symmetric matrix: Hat(a) b = a × b.
template <typename T>
Mat3T<T> Hat(const Vec3T<T>& a) {
  Mat3T<T> m;
  m << T(0), -a.z(), a.y(), a.z(), T(0), -a.x(), -a.y(), a.x(), T(0);
  return m;
}

template <typename T>
class SO3T {
 public:
  using Quaternion = Eigen::Quaternion<T>;
  SO3T() : q_(Quaternion::Identity()) {}
  // `q` need not be exactly unit; it is normalised.
  explicit SO3T(const Quaternion& q) : q_(q.normalized()) {}
  explicit SO3T(const Mat3T<T>& r) : q_(Quaternion(r).normalized()) {}

  static SO3T Exp(const Vec3T<T>& omega) {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T theta_sq = omega.squaredNorm();
    T real, imag_factor;
    if (theta_sq < T(1e-12)) {
      // Taylor: cos(θ/2) ≈ 1 − θ²/8, sin(θ/2)/θ ≈ 1/2 − θ²/48 (no sqrt: safe for Jets at 0).
      real = T(1) - theta_sq / T(8);
      imag_factor = T(0.5) - theta_sq / T(48);
    } else {
      const T theta = sqrt(theta_sq);
      real = cos(theta / T(2));
      imag_factor = sin(theta / T(2)) / theta;
    }
    SO3T r;
    r.q_ = Quaternion(real, imag_factor * omega.x(), imag_factor * omega.y(),
                      imag_factor * omega.z());
    r.q_.normalize();
    return r;
  }

  // Rotation vector with angle in [0, π].
  Vec3T<T> Log() const {
    using std::atan2;
    using std::sqrt;
    Quaternion q = q_;
    if (q.w() < T(0)) q.coeffs() = -q.coeffs();  // shortest rotation, angle ≤ π
    const T n_sq = q.vec().squaredNorm();
    if (n_sq < T(1e-16)) {
      // θ = 2 atan(n / w) ≈ 2 n / w (1 − n²/(3 w²))
      const T w = q.w();
      return (T(2) / w - T(2) * n_sq / (T(3) * w * w * w)) * q.vec();
    }
    const T n = sqrt(n_sq);
    const T theta = T(2) * atan2(n, q.w());
    return (theta / n) * q.vec();
  }

  SO3T Inverse() const {
    SO3T r;
    r.q_ = q_.conjugate();
    return r;
  }
  SO3T operator*(const SO3T& o) const {
    SO3T r;
    r.q_ = (q_ * o.q_).normalized();
    return r;
  }
  Vec3T<T> operator*(const Vec3T<T>& p) const { return q_ * p; }

  Mat3T<T> matrix() const { return q_.toRotationMatrix(); }
  const Quaternion& quaternion() const { return q_; }

  // Adjoint of SO(3) is the rotation matrix itself: R Exp(ω) R⁻¹ = Exp(R ω).
  Mat3T<T> Adjoint() const { return matrix(); }

  template <typename U>
  SO3T<U> cast() const {
    return SO3T<U>(q_.template cast<U>());
  }

 private:
  Quaternion q_;
};

using SO3 = SO3T<double>;

// Left Jacobian of SO(3): Exp(ω + δ) ≈ Exp(J_l(ω) δ) Exp(ω). Also the "V" of SE(3)'s Exp.
template <typename T>
Mat3T<T> SO3LeftJacobian(const Vec3T<T>& omega) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta_sq = omega.squaredNorm();
  const Mat3T<T> W = Hat(omega);
  if (theta_sq < T(1e-10)) {
    return Mat3T<T>::Identity() + T(0.5) * W + (T(1) / T(6)) * W * W;
  }
  const T theta = sqrt(theta_sq);
  return Mat3T<T>::Identity() + ((T(1) - cos(theta)) / theta_sq) * W +
         ((theta - sin(theta)) / (theta_sq * theta)) * W * W;
}

// Right Jacobian: Exp(ω + δ) ≈ Exp(ω) Exp(J_r(ω) δ); J_r(ω) = J_l(−ω).
template <typename T>
Mat3T<T> SO3RightJacobian(const Vec3T<T>& omega) {
  return SO3LeftJacobian<T>(-omega);
}

// Inverse of the left Jacobian (used by SE(3) Log).
template <typename T>
Mat3T<T> SO3LeftJacobianInverse(const Vec3T<T>& omega) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta_sq = omega.squaredNorm();
  const Mat3T<T> W = Hat(omega);
  if (theta_sq < T(1e-10)) {
    return Mat3T<T>::Identity() - T(0.5) * W + (T(1) / T(12)) * W * W;
  }
  const T theta = sqrt(theta_sq);
  const T c = T(1) / theta_sq - (T(1) + cos(theta)) / (T(2) * theta * sin(theta));
  return Mat3T<T>::Identity() - T(0.5) * W + c * W * W;
}

// SLERP at fraction s (any real s: s outside [0, 1] extrapolates along the same geodesic).
template <typename T>
SO3T<T> Slerp(const SO3T<T>& a, const SO3T<T>& b, T s) {
  return a * SO3T<T>::Exp(s * (a.Inverse() * b).Log());
}

}  // namespace rsslam
