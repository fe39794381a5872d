// A host pixel at an inverse depth seen from a target keyframe, both rolling shutter (Schubert et
// al. 2018): the pixel's ray leaves the camera of its own row in the host, and lands in the row of
// the target whose camera sees it there (tracking/rs_projection.h's fixed point and implicit
// derivatives, with the world as its keyframe).
//
// With T_W_c(τ) = T_W_k · [Exp(τ ω) | τ v] (τ the row time after the first row):
//   X = T_W_h(τ_h) · (x_n, y_n, 1) / ρ,   q(τ) = Exp(−τ ω_t) (T_t_W X − τ v_t),   τ_t = τ(y_n(q)).
// Jacobians are with respect to the right increments of both poses (T_W_k ← T_W_k Exp(ξ)), both
// velocities and ρ; the target row's dependence on them enters through implicit differentiation
// (dy/dθ = ∂y/∂θ / (1 − b ∂y/∂τ)). Global shutter: zero velocities and the same formulas.
#pragma once

#include <Eigen/Core>
#include <limits>

#include "rsslam/camera/pinhole.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/map/keyframe_rows.h"

namespace rsslam::window {

struct FramePose {
  SE3 T_W_k;
  Vec6 velocity = Vec6::Zero();
};

// A target's pose with its inverse, which every projection into it needs: built once per target
// and pass over the points, not once per projection.
struct TargetPose {
  TargetPose(const FramePose& p)  // NOLINT(google-explicit-constructor): a pose is a target
      : pose(p), T_t_W(p.T_W_k.Inverse()), R_t_W(T_t_W.rotationMatrix()) {}
  FramePose pose;
  SE3 T_t_W;
  Mat3 R_t_W;
};

struct Projection {
  bool valid = false;                                  // in front of the target camera
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();     // level-0 target pixel
  Eigen::Matrix<double, 2, 12> d_host;                 // ∂pixel / ∂(ξ_h, ν_h)
  Eigen::Matrix<double, 2, 12> d_target;               // ∂pixel / ∂(ξ_t, ν_t)
  Eigen::Vector2d d_idepth = Eigen::Vector2d::Zero();  // ∂pixel / ∂ρ
  double tau_target = 0;                               // the target row's time after its first row
  Mat3 R_target;                                       // Exp(−τ ω_t) at tau_target, when valid
};

// The derivatives a projection computes: none, those of the poses and ρ, or the velocities' too
// (a solve that holds the velocities reads no velocity column: they are zero then).
enum class Derivatives { kNone, kPose, kPoseVelocity };

// The host side alone: pixel (u, v) at inverse depth ρ as a world point, with its derivatives
// with respect to (ξ_h, ν_h) and ρ as `derivatives` asks. It does not depend on the target, so
// a point's targets share it.
struct HostPoint {
  Vec3 X;
  Eigen::Matrix<double, 3, 12> d_host;
  Vec3 d_idepth;
};
HostPoint HostRay(const PinholeCamera& camera, const RowTimeModel& rows, const FramePose& host,
                  double u, double v, double idepth, Derivatives derivatives);

// The target side: the host point seen from `target` (its derivatives need the host point's);
// `R_start`, when given, is Exp(−τ_start ω_t) (a neighbouring pixel's R_target).
Projection ProjectHostPoint(const PinholeCamera& camera, const RowTimeModel& rows,
                            const HostPoint& host_point, const TargetPose& target,
                            Derivatives derivatives, int iterations = 3,
                            double tau_start = std::numeric_limits<double>::quiet_NaN(),
                            const Mat3* R_start = nullptr);

// Both sides: `iterations` fixed-point steps on the target row (ProjectRs's, whose test states
// their accuracy), the first from `tau_start` when given (a neighbouring pixel's row time: two
// steps are then enough); `jacobians` false computes the pixel only.
Projection ProjectPoint(const PinholeCamera& camera, const RowTimeModel& rows,
                        const FramePose& host, const FramePose& target, double u, double v,
                        double idepth, bool jacobians, int iterations = 3,
                        double tau_start = std::numeric_limits<double>::quiet_NaN());

}  // namespace rsslam::window
