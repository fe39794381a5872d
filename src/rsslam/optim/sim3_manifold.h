// Ceres manifold for Sim(3) poses, and the parameter-block layout the pose graph uses.
//
// A pose is 8 doubles: [qx qy qz qw, tx ty tz, s] (Eigen's quaternion coefficient order, then
// translation, then scale). The tangent is ζ = (v, ω, σ) ∈ R⁷ (geometry/sim3.h) with a LEFT
// update, x ⊞ δ = Exp(δ) · x, and x ⊟ y = Log(x · y⁻¹). Jacobians come from automatic
// differentiation through the templated group code.
#pragma once

#include <ceres/autodiff_manifold.h>

#include <array>

#include "rsslam/geometry/sim3.h"

namespace rsslam::optim {

constexpr int kSim3Ambient = 8;
constexpr int kSim3Tangent = 7;

template <typename T>
Sim3T<T> Sim3FromParams(const T* p) {
  const Eigen::Quaternion<T> q(p[3], p[0], p[1], p[2]);
  return Sim3T<T>(SO3T<T>(q), p[7], Vec3T<T>(p[4], p[5], p[6]));
}

template <typename T>
void Sim3ToParams(const Sim3T<T>& s, T* p) {
  const auto& q = s.so3().quaternion();
  p[0] = q.x();
  p[1] = q.y();
  p[2] = q.z();
  p[3] = q.w();
  p[4] = s.translation().x();
  p[5] = s.translation().y();
  p[6] = s.translation().z();
  p[7] = s.scale();
}

inline std::array<double, kSim3Ambient> Sim3Params(const Sim3& s) {
  std::array<double, kSim3Ambient> p;
  Sim3ToParams(s, p.data());
  return p;
}

struct Sim3LeftPlus {
  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    const Vec7T<T> d = Eigen::Map<const Vec7T<T>>(delta);
    Sim3ToParams(Sim3T<T>::Exp(d) * Sim3FromParams(x), x_plus_delta);
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    const Vec7T<T> d = (Sim3FromParams(y) * Sim3FromParams(x).Inverse()).Log();
    Eigen::Map<Vec7T<T>> out(y_minus_x);
    out = d;
    return true;
  }
};

using Sim3Manifold = ceres::AutoDiffManifold<Sim3LeftPlus, kSim3Ambient, kSim3Tangent>;

}  // namespace rsslam::optim
