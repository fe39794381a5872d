// The row cameras of a raw rolling-shutter keyframe (Kim, Cadena & Reid 2016): the one place
// that says where a keyframe pixel and its inverse depth are in space.
//
// A keyframe made from a raw rolling-shutter frame keeps that frame's image and the velocity
// ν = (v, ω) it was tracked with (tracking/rs_projection.h's model, first-row camera coordinates,
// keyframe units per second). Row r was exposed τ_r after the first row (eq. 3.4 with a per-frame
// t_r, DESIGN.md §4: τ_r = (r / H) t_r top to bottom), by the row camera
//   T_kf_row(τ_r) = [Exp(τ_r ω) | τ_r v]                                                (R1)
// relative to the keyframe's first-row camera (the keyframe's own frame, S_w_kf's). The inverse
// depth ρ of pixel u = (x, y) in row y is along that row camera's ray, so the pixel's point is
//   X_kf = T_kf_row(τ_y) · K⁻¹ (x, y, 1)ᵀ / ρ.                                            (R2)
// Projecting a point X_kf (first-row coordinates) into the raw keyframe is the fixed point of
// the row the point lands in (as the aware tracker finds a frame point's row):
//   q(τ) = T_kf_row(τ)⁻¹ X_kf = Exp(−τ ω)(X_kf − τ v),  τ = a + b q_y / q_z               (R3)
// with RowTimeModel's a, b; the pixel is K q / q_z and its inverse depth 1 / q_z, the row
// camera's, as (R2) reads it back. The iteration contracts by the rows the image moves per row
// of readout (≈ 0.1 at 200°/s with t_r = 30 ms), so a few steps reach sub-millipixel accuracy.
// A keyframe without velocity (a rectified keyframe, a global-shutter camera) has every row at
// the first row's pose: (R2) and (R3) are the pinhole back-projection and projection.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/geometry/so3.h"

namespace rsslam {

// τ = a + b y_n for a frame of the given timing and level-0 camera (row = fy y_n + cy): the row
// time after the first row as a function of the normalised image coordinate, the same at every
// pyramid level (level l's row y has y_n = (y − cy_l) / fy_l).
struct RowTimeModel {
  double a = 0, b = 0;  // seconds, seconds per unit of y_n

  static RowTimeModel From(const RollingShutterTiming& timing, const PinholeCamera& camera0) {
    // RowTime(0, row, H) = α + β row (linear in the row for either order).
    const double alpha = timing.RowTime(0.0, 0.0, camera0.height);
    const double beta = timing.RowTime(0.0, 1.0, camera0.height) - alpha;
    return {alpha + beta * camera0.cy, beta * camera0.fy};
  }
  double Tau(double yn) const { return a + b * yn; }
};

// The camera-to-reference pose at τ after the first row, T_ref_f · [Exp(τ ω) | τ v] (R1).
inline SE3 PoseAtRowTime(const SE3& T_ref_f, const Vec6& velocity, double tau_s) {
  return T_ref_f * SE3(SO3::Exp(tau_s * velocity.tail<3>()), tau_s * velocity.head<3>());
}

// What a keyframe keeps of its rolling-shutter exposure (Keyframe::rows).
struct KeyframeRowMotion {
  // (v, ω) per second in the keyframe's first-row camera, v in keyframe units (scaled with the
  // keyframe's depth normalisation). Zero: every row has the first row's pose.
  Vec6 velocity = Vec6::Zero();
  RollingShutterTiming timing;  // readout 0: global shutter

  bool moving() const { return !timing.is_global_shutter() && !velocity.isZero(0.0); }
};

// (R1)–(R3) for the rows of one pyramid level of a keyframe.
class KeyframeRows {
 public:
  KeyframeRows() = default;
  // `camera0` the keyframe's level-0 camera, `camera` the level's (PinholeCamera::AtLevel).
  KeyframeRows(const KeyframeRowMotion& motion, const PinholeCamera& camera0,
               const PinholeCamera& camera)
      : camera_(camera),
        rows_(RowTimeModel::From(motion.timing, camera0)),
        v_(motion.velocity.head<3>()),
        w_(motion.velocity.tail<3>()),
        moving_(motion.moving()) {
    if (!moving_) return;
    T_kf_row_.reserve(camera.height);
    for (int y = 0; y < camera.height; ++y) T_kf_row_.push_back(PoseAtTau(TauOfRow(y)));
  }

  bool moving() const { return moving_; }
  const PinholeCamera& camera() const { return camera_; }

  // τ of (a sub-pixel) row y of this level, seconds after the first row.
  double TauOfRow(double y) const { return rows_.Tau((y - camera_.cy) / camera_.fy); }
  // T_kf_row (R1) at τ, and of integer row y (0 ≤ y < height).
  SE3 PoseAtTau(double tau) const { return SE3(SO3::Exp(tau * w_), tau * v_); }
  SE3 RowPose(int y) const { return moving_ ? T_kf_row_[y] : SE3(); }

  // (R2): the point of pixel (x, y) at inverse depth `idepth` along its row camera's ray.
  Vec3 BackProject(double x, double y_row, double idepth) const {
    const Vec3 ray((x - camera_.cx) / camera_.fx, (y_row - camera_.cy) / camera_.fy, 1.0);
    if (!moving_) return ray / idepth;
    const int y = static_cast<int>(y_row + 0.5);
    const SE3& T = T_kf_row_[y < 0 ? 0 : y >= camera_.height ? camera_.height - 1 : y];
    return T * (ray / idepth);
  }

  struct Projection {
    bool in_front = false;  // q_z > 0 at the fixed point
    double u = 0, v = 0;    // pixel of this level
    double idepth = 0;      // 1 / q_z, along the row camera's ray (R2)
    double tau = 0;         // the row's time after the first row
  };
  // (R3): the point p_kf (first-row coordinates) in the raw keyframe, `iterations` fixed-point
  // steps from the first-row projection's row.
  Projection Project(const Vec3& p_kf, int iterations = 4) const {
    Projection out;
    Vec3 q = p_kf;
    if (moving_) {
      for (int k = 0; k < iterations && q.z() > 0; ++k) {
        out.tau = rows_.Tau(q.y() / q.z());
        q = SO3::Exp(-out.tau * w_) * (p_kf - out.tau * v_);
      }
    }
    out.in_front = q.z() > 0;
    if (!out.in_front) return out;
    out.idepth = 1.0 / q.z();
    out.u = camera_.fx * q.x() * out.idepth + camera_.cx;
    out.v = camera_.fy * q.y() * out.idepth + camera_.cy;
    return out;
  }

 private:
  PinholeCamera camera_;
  RowTimeModel rows_;
  Vec3 v_ = Vec3::Zero(), w_ = Vec3::Zero();
  bool moving_ = false;
  std::vector<SE3> T_kf_row_;  // per row of this level (moving only)
};

}  // namespace rsslam
