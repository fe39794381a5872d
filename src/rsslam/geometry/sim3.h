// Sim(3): similarity transforms p ↦ s R p + t, for keyframe poses whose monocular scale drifts.
// S_a_b maps points of frame b to frame a.
//
// Tangent ζ = (v, ω, σ) ∈ R⁷ with s = e^σ. Exp(ζ) = [Exp(ω), e^σ, W(σ, ω) v] where
// W = ∫₀¹ e^{σu} Exp(uω) du = a I + b [ω]× + c [ω]×² (coefficients below, with Taylor branches).
// Left perturbation: S' = Exp(δ) S.
#pragma once

#include <cmath>

#include "rsslam/geometry/se3.h"

namespace rsslam {

template <typename T>
using Vec7T = Eigen::Matrix<T, 7, 1>;
using Vec7 = Vec7T<double>;
using Mat7 = Eigen::Matrix<double, 7, 7>;

namespace detail {
// W(σ, ω) of Sim(3)'s Exp; see the header comment.
template <typename T>
Mat3T<T> Sim3W(T sigma, const Vec3T<T>& omega) {
  using std::abs;
  using std::cos;
  using std::exp;
  using std::sin;
  using std::sqrt;
  const T theta_sq = omega.squaredNorm();
  const Mat3T<T> W = Hat(omega);
  const Mat3T<T> W2 = W * W;
  const T eps(1e-5);
  T a, b, c;
  if (abs(sigma) < eps) {
    // First order in σ (error O(σ²) < 1e-10).
    a = T(1) + sigma / T(2);
    if (theta_sq < T(1e-10)) {
      b = T(0.5) + sigma / T(3);
      c = T(1) / T(6) + sigma / T(8);
    } else {
      const T theta = sqrt(theta_sq);
      const T st = sin(theta), ct = cos(theta);
      b = (T(1) - ct) / theta_sq + sigma * (st - theta * ct) / (theta_sq * theta);
      c = (theta - st) / (theta_sq * theta) +
          sigma * (T(0.5) - (ct + theta * st - T(1)) / theta_sq) / theta_sq;
    }
  } else {
    const T es = exp(sigma);
    a = (es - T(1)) / sigma;
    if (theta_sq < T(1e-10)) {
      b = (es * (sigma - T(1)) + T(1)) / (sigma * sigma);
      c = (es * (sigma * sigma - T(2) * sigma + T(2)) - T(2)) / (T(2) * sigma * sigma * sigma);
    } else {
      const T theta = sqrt(theta_sq);
      const T st = sin(theta), ct = cos(theta);
      const T den = sigma * sigma + theta_sq;
      b = (es * (sigma * st - theta * ct) + theta) / (den * theta);
      const T int_cos = (es * (sigma * ct + theta * st) - sigma) / den;
      c = (a - int_cos) / theta_sq;
    }
  }
  return a * Mat3T<T>::Identity() + b * W + c * W2;
}
}  // namespace detail

template <typename T>
class Sim3T {
 public:
  Sim3T() : s_(T(1)), t_(Vec3T<T>::Zero()) {}
  Sim3T(const SO3T<T>& r, T scale, const Vec3T<T>& t) : r_(r), s_(scale), t_(t) {}
  explicit Sim3T(const SE3T<T>& se3) : r_(se3.so3()), s_(T(1)), t_(se3.translation()) {}

  static Sim3T Exp(const Vec7T<T>& zeta) {
    using std::exp;
    const Vec3T<T> v = zeta.template head<3>();
    const Vec3T<T> omega = zeta.template segment<3>(3);
    const T sigma = zeta(6);
    return Sim3T(SO3T<T>::Exp(omega), exp(sigma), detail::Sim3W<T>(sigma, omega) * v);
  }
  Vec7T<T> Log() const {
    using std::log;
    const Vec3T<T> omega = r_.Log();
    const T sigma = log(s_);
    Vec7T<T> zeta;
    zeta.template head<3>() = detail::Sim3W<T>(sigma, omega).lu().solve(t_);
    zeta.template segment<3>(3) = omega;
    zeta(6) = sigma;
    return zeta;
  }

  Sim3T Inverse() const {
    const SO3T<T> ri = r_.Inverse();
    const T si = T(1) / s_;
    return Sim3T(ri, si, -(si * (ri * t_)));
  }
  Sim3T operator*(const Sim3T& o) const {
    return Sim3T(r_ * o.r_, s_ * o.s_, s_ * (r_ * o.t_) + t_);
  }
  Vec3T<T> operator*(const Vec3T<T>& p) const { return s_ * (r_ * p) + t_; }

  const SO3T<T>& so3() const { return r_; }
  T scale() const { return s_; }
  const Vec3T<T>& translation() const { return t_; }
  Vec3T<T>& translation() { return t_; }
  Mat3T<T> rotationMatrix() const { return r_.matrix(); }
  // The rigid part with the translation kept as is (scale dropped): used to write poses.
  SE3T<T> ToSE3() const { return SE3T<T>(r_, t_); }
  Eigen::Matrix<T, 4, 4> matrix() const {
    Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Identity();
    m.template block<3, 3>(0, 0) = s_ * r_.matrix();
    m.template block<3, 1>(0, 3) = t_;
    return m;
  }

  // Ad_S with S Exp(ζ) S⁻¹ = Exp(Ad_S ζ), ζ = (v, ω, σ):
  // [[sR, [t]× R, −t], [0, R, 0], [0, 0, 1]].
  Eigen::Matrix<T, 7, 7> Adjoint() const {
    Eigen::Matrix<T, 7, 7> ad = Eigen::Matrix<T, 7, 7>::Zero();
    const Mat3T<T> R = r_.matrix();
    ad.template block<3, 3>(0, 0) = s_ * R;
    ad.template block<3, 3>(0, 3) = Hat(t_) * R;
    ad.template block<3, 1>(0, 6) = -t_;
    ad.template block<3, 3>(3, 3) = R;
    ad(6, 6) = T(1);
    return ad;
  }

  template <typename U>
  Sim3T<U> cast() const {
    return Sim3T<U>(r_.template cast<U>(), U(s_), t_.template cast<U>());
  }

 private:
  SO3T<T> r_;
  T s_;
  Vec3T<T> t_;
};

using Sim3 = Sim3T<double>;

// d(Exp(δ) S p)/dδ at δ = 0, with q = S p: [I, −[q]×, q].
inline Eigen::Matrix<double, 3, 7> DPointDLeftPerturbationSim3(const Vec3& q) {
  Eigen::Matrix<double, 3, 7> j;
  j.block<3, 3>(0, 0).setIdentity();
  j.block<3, 3>(0, 3) = -Hat(q);
  j.block<3, 1>(0, 6) = q;
  return j;
}

}  // namespace rsslam
