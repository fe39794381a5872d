// Rolling-shutter-aware direct alignment (Kim, Cadena & Reid 2016; Schubert et al. 2018): every
// keyframe point is projected with the pose of the row it lands in (rs_projection.h), and the
// first-row pose T_kf_f is estimated jointly with the frame's velocity ν = (v, ω) — 12
// parameters (14 with affine brightness) — by the same Levenberg–Marquardt scheme, residual,
// weights (eqs. 2.15–2.17, Huber) and loss criteria as SE3Tracker, plus constant-velocity
// priors on ν: towards a fixed prediction, and towards the motion from an earlier frame to the
// pose being estimated (which couples pose and velocity; Options). With t_r = 0 the velocity has no
// effect on the residuals and the pose follows SE3Tracker's steps.
//
// The per-point pass (rs_se3_kernel.inc) writes the point in its row's camera as a polynomial
// in the row time with per-evaluation coefficients (a fixed-point step is one Horner sweep, no
// rotation per point), takes the row rotations' Rodrigues coefficients from their series, and
// forms the 12×12 normal equations by register tiles per chunk; it runs as an AVX2+FMA build
// where the CPU has it (SE3Tracker::Options::allow_avx2) and as the x86-64 baseline otherwise.
// The Levenberg–Marquardt loop is SE3Tracker's (levenberg_marquardt.h). Evaluation keeps its
// scratch on the stack.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/tracking/rs_projection.h"
#include "rsslam/tracking/se3_tracker.h"

namespace rsslam {

using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;

struct RsTrackingResult {
  // Pose at the first-row time (T_kf_f) and the usual quality fields and loss flags.
  SE3TrackingResult tracking;
  // Velocity (v, ω) in first-row camera coordinates per second; v in keyframe units.
  Vec6 velocity = Vec6::Zero();
};

// Row times of a level's points carried from one evaluation to the next (warm start): the
// fixed point starts from `from` (nullptr: from the zero-motion rows) and the row each point's
// next step would take is written to `to` (nullptr: not kept); PadToLanes(num_points) floats.
struct RsRowTimes {
  const float* from = nullptr;
  float* to = nullptr;
};

// An earlier tracked frame a for the motion prior (RsSE3TrackerParams::motion_prior_weight_*):
// its first-row pose in keyframe coordinates and its first-row time before the frame's, Δt > 0.
// dt_s = 0: no anchor (the motion prior is off).
struct RsMotionAnchor {
  SE3 T_kf_a;
  double dt_s = 0;
};

// What the aware tracker adds to SE3Tracker's options.
struct RsSE3TrackerParams {
  // Constant-velocity prior ½ (ν − ν_prior)ᵀ W (ν − ν_prior), W = diag(w_v I, w_ω I), in the
  // units of the summed normalised Huber cost: 1 per (rad/s)² is a σ of 1 rad/s, weak against
  // the finest levels' data but it keeps the coarsest levels from inventing a velocity.
  double velocity_prior_weight_v = 1.0;  // per (keyframe unit / s)²
  double velocity_prior_weight_w = 1.0;  // per (rad / s)²
  // Constant-velocity prior coupled to the pose: e = ν − ν_cv(T_f_kf), ν_cv the velocity of the
  // constant motion from the anchor frame to the pose being estimated (VelocityFromAnchor). Its
  // lever (a frame interval) is longer than the readout's, so pose errors no longer trade off
  // against the velocity freely. 0: off.
  double motion_prior_weight_v = 0.0;  // per (keyframe unit / s)²
  double motion_prior_weight_w = 0.0;  // per (rad / s)²
  // Fixed-point steps on the row per point and evaluation (3: within 0.02 px at 200°/s), and
  // per evaluation when the rows start from the previous evaluation's (0: always cold).
  int row_iterations = 3;
  int warm_row_iterations = 1;

  template <class V>
  void Visit(V& v) {
    v(velocity_prior_weight_v,
      Opt("velocity_prior_weight_v", "Prior towards the predicted v").Unit("(unit/s)^-2").Min(0));
    v(velocity_prior_weight_w,
      Opt("velocity_prior_weight_w", "Prior towards the predicted w").Unit("(rad/s)^-2").Min(0));
    v(motion_prior_weight_v,
      Opt("motion_prior_weight_v", "Prior tying v to the motion since the anchor frame")
          .Unit("(unit/s)^-2")
          .Min(0));
    v(motion_prior_weight_w,
      Opt("motion_prior_weight_w", "Prior tying w to the motion since the anchor frame")
          .Unit("(rad/s)^-2")
          .Min(0));
    v(row_iterations, Opt("row_iterations", "Fixed-point steps on the row").Range(1, 20));
    v(warm_row_iterations, Opt("warm_row_iterations", "... from the last rows").Range(0, 20));
  }
};

class RsSE3Tracker {
 public:
  struct Options {
    SE3Tracker::Options base;  // levels, LM schedule, weights, loss criteria
    RsSE3TrackerParams rs;
    void Check() const;  // throws InputError
  };

  RsSE3Tracker();
  explicit RsSE3Tracker(const Options& options);

  // Aligns the rolling-shutter `frame` to `reference`. `timing` is the frame's readout
  // (t_r = 0: global shutter); the guesses are the first-row pose and the velocity, and
  // `velocity_prior` the constant-velocity prediction the prior pulls towards; `anchor` the
  // earlier frame of the motion prior (Options::motion_prior_weight_*).
  RsTrackingResult Track(const TrackingReference& reference, const TrackingFrame& frame,
                         const RollingShutterTiming& timing, const SE3& T_kf_f_guess,
                         const Vec6& velocity_guess, const Vec6& velocity_prior,
                         const AffineBrightness& affine_guess = {},
                         const RsMotionAnchor& anchor = {});

  // The priors at (T_f_kf, ν): their cost ½ Σ w e², and their information (Jᵀ W J) and
  // gradient (Jᵀ W e) over θ's first 12 entries. Exposed for tests.
  struct PriorTerms {
    double cost = 0;
    Mat12 H = Mat12::Zero();
    Vec12 g = Vec12::Zero();
  };
  PriorTerms Priors(const SE3& T_f_kf, const Vec6& velocity, const Vec6& velocity_prior,
                    const RsMotionAnchor& anchor) const;

  // The motion prior's target ν_tgt(T_f_kf) and ∂ν_tgt/∂δ (VelocityFromAnchor); anchor.dt_s > 0.
  AnchoredVelocity MotionTarget(const SE3& T_f_kf, const RsMotionAnchor& anchor) const;

  // Normal equations of one level over θ = (δ of T_f_kf, v, ω, a, b): dim 12 or 14; the prior
  // is not included. Exposed for tests.
  struct NormalEquations {
    int dim = 12;
    Eigen::Matrix<double, 14, 14> H = Eigen::Matrix<double, 14, 14>::Zero();
    Eigen::Matrix<double, 14, 1> g = Eigen::Matrix<double, 14, 1>::Zero();
    double cost_sum = 0;  // Σ Huber(r/σ)
    int num_residuals = 0;
    int good = 0, bad = 0;
    double residual_to_contrast = 0;
  };
  using RowTimes = RsRowTimes;
  NormalEquations Evaluate(const TrackingReferenceLevel& ref, const TrackingFrameLevel& frame,
                           const RowTimeModel& rows, const SE3& T_f_kf, const Vec6& velocity,
                           const AffineBrightness& affine, const RowTimes& row_times = {}) const;

  const Options& options() const { return options_; }
  void SetMaxFinalCost(double max_final_cost);  // > 0, InputError otherwise

 private:
  Options options_;
};

}  // namespace rsslam
