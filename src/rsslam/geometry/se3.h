// SE(3): rigid transforms. Named by the frames they connect (DESIGN.md §4): T_a_b maps points
// in frame b to frame a, so T_a_c = T_a_b * T_b_c.
//
// Tangent ξ = (v, ω) ∈ R⁶, translation part first. Exp(ξ) = [Exp(ω), J_l(ω) v].
// Left perturbation: T' = Exp(δ) T.
#pragma once

#include "rsslam/geometry/so3.h"

namespace rsslam {

template <typename T>
using Vec6T = Eigen::Matrix<T, 6, 1>;
using Vec6 = Vec6T<double>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

template <typename T>
class SE3T {
 public:
  SE3T() : t_(Vec3T<T>::Zero()) {}
  SE3T(const SO3T<T>& r, const Vec3T<T>& t) : r_(r), t_(t) {}
  // From a 4×4 (or 3×4) matrix; the rotation block is re-orthonormalised.
  template <typename Derived>
  static SE3T FromMatrix(const Eigen::MatrixBase<Derived>& m) {
    return SE3T(SO3T<T>(Mat3T<T>(m.template block<3, 3>(0, 0))), m.template block<3, 1>(0, 3));
  }

  static SE3T Exp(const Vec6T<T>& xi) {
    const Vec3T<T> v = xi.template head<3>();
    const Vec3T<T> omega = xi.template tail<3>();
    return SE3T(SO3T<T>::Exp(omega), SO3LeftJacobian<T>(omega) * v);
  }
  Vec6T<T> Log() const {
    const Vec3T<T> omega = r_.Log();
    Vec6T<T> xi;
    xi.template head<3>() = SO3LeftJacobianInverse<T>(omega) * t_;
    xi.template tail<3>() = omega;
    return xi;
  }

  SE3T Inverse() const {
    const SO3T<T> ri = r_.Inverse();
    return SE3T(ri, -(ri * t_));
  }
  SE3T operator*(const SE3T& o) const { return SE3T(r_ * o.r_, r_ * o.t_ + t_); }
  Vec3T<T> operator*(const Vec3T<T>& p) const { return r_ * p + t_; }

  const SO3T<T>& so3() const { return r_; }
  SO3T<T>& so3() { return r_; }
  const Vec3T<T>& translation() const { return t_; }
  Vec3T<T>& translation() { return t_; }
  Mat3T<T> rotationMatrix() const { return r_.matrix(); }
  Eigen::Matrix<T, 4, 4> matrix() const {
    Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Identity();
    m.template block<3, 3>(0, 0) = r_.matrix();
    m.template block<3, 1>(0, 3) = t_;
    return m;
  }

  // Ad_T such that T Exp(ξ) T⁻¹ = Exp(Ad_T ξ), for ξ = (v, ω).
  Eigen::Matrix<T, 6, 6> Adjoint() const {
    Eigen::Matrix<T, 6, 6> ad = Eigen::Matrix<T, 6, 6>::Zero();
    const Mat3T<T> R = r_.matrix();
    ad.template block<3, 3>(0, 0) = R;
    ad.template block<3, 3>(0, 3) = Hat(t_) * R;
    ad.template block<3, 3>(3, 3) = R;
    return ad;
  }

  template <typename U>
  SE3T<U> cast() const {
    return SE3T<U>(r_.template cast<U>(), t_.template cast<U>());
  }

 private:
  SO3T<T> r_;
  Vec3T<T> t_;
};

using SE3 = SE3T<double>;

// d(Exp(δ) T p)/dδ at δ = 0, with q = T p: [I, −[q]×]. The tracker chains this with the
// projection Jacobian.
inline Eigen::Matrix<double, 3, 6> DPointDLeftPerturbation(const Vec3& q) {
  Eigen::Matrix<double, 3, 6> j;
  j.block<3, 3>(0, 0).setIdentity();
  j.block<3, 3>(0, 3) = -Hat(q);
  return j;
}

// Interpolation between two poses at fraction s (s outside [0, 1] extrapolates):
// SLERP on rotation and linear on translation — the model of thesis §3.1 "Pose interpolation".
inline SE3 InterpolateSlerpLinear(const SE3& a, const SE3& b, double s) {
  return SE3(Slerp(a.so3(), b.so3(), s), (1.0 - s) * a.translation() + s * b.translation());
}

// Geodesic (constant-twist, screw motion) interpolation: a Exp(s Log(a⁻¹ b)).
inline SE3 InterpolateGeodesic(const SE3& a, const SE3& b, double s) {
  return a * SE3::Exp(s * (a.Inverse() * b).Log());
}

}  // namespace rsslam
