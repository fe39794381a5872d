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

// An earlier tracked frame a for the motion prior (RsSE3Tracker::Options::motion_prior_weight_*):
// its first-row pose in keyframe coordinates and its first-row time before the frame's, Δt > 0.
// dt_s = 0: no anchor (the motion prior is off). For the prior's trend
// (Options::motion_prior_trend) a frame b before a, Δt_b > Δt before the frame (dt_b_s = 0: none,
// the trend is off), and the time after the frame's first row the velocity is meant for
// (target_s: the middle of the readout, t_r / 2).
// Or, with accel_valid, the trend from a fitted acceleration (motion_trend.h): accel_p in the
// camera of an earlier frame p whose orientation in the keyframe is R_kf_p (rs_projection.h,
// FittedTrendVelocity); it is used instead of b.
struct RsMotionAnchor {
  SE3 T_kf_a;
  double dt_s = 0;
  SE3 T_kf_b;
  double dt_b_s = 0;
  double target_s = 0;
  bool accel_valid = false;
  Vec6 accel_p = Vec6::Zero();
  SO3 R_kf_p;
};

class RsSE3Tracker {
 public:
  struct Options {
    SE3Tracker::Options base;  // levels, LM schedule, weights, loss criteria
    // Constant-velocity prior ½ (ν − ν_prior)ᵀ W (ν − ν_prior), W = diag(w_v I, w_ω I), in the
    // units of the summed normalised Huber cost. Information 1 per (rad/s)² ≈ a prior σ of
    // 1 rad/s (57°/s) on ω: weak against the data of the finest levels (thousands of residuals
    // with readout lever arms of up to t_r), but it keeps the coarsest levels, where few points
    // see little of the readout, from inventing a velocity. w_v per (keyframe unit / s)²:
    // σ = 1 unit/s (the keyframe's mean depth per second). These suit exact depth (tests); with
    // estimated depth the velocity follows the depth errors and the system ties it to the pose
    // instead (motion_prior_* below; system/options.h, RollingShutterOptions::aware_*).
    double velocity_prior_weight_v = 1.0;
    double velocity_prior_weight_w = 1.0;
    // Constant-velocity prior coupled to the pose: ½ eᵀ W_m e with e = ν − ν_cv(T_f_kf), ν_cv
    // the velocity of the constant motion from the anchor frame (RsMotionAnchor) to the pose
    // being estimated (rs_projection.h, VelocityFromAnchor), W_m = diag(w_v I, w_ω I), same
    // units as above. Unlike the prior towards a fixed prediction it moves with the pose: the
    // velocity over the readout must agree with the motion since the anchor, whose Δt (a frame
    // interval or more) is a longer lever than the readout, so a pose error no longer trades
    // off against the velocity freely. Its Jacobian covers pose and velocity. 0: off (as
    // without an anchor).
    double motion_prior_weight_v = 0.0;
    double motion_prior_weight_w = 0.0;
    // The motion prior's target follows the acceleration: the mean velocity from a to the frame
    // describes the middle of that interval, Δt/2 before the frame, and lags the readout's
    // velocity when the motion changes (the fast preset's bursts). With an anchor b
    // (RsMotionAnchor::dt_b_s) the target is extrapolated linearly from the mean velocities
    // b → a (fixed) and a → f (tied to the pose) to the anchor's target time (the middle of the
    // readout): ν_tgt = ν_af + κ (ν_af − R_f_a ν_ba), κ = trend (target_s + Δt/2) / (Δt_b / 2)
    // (rs_projection.h, TrendVelocityFromAnchors). 1: the full linear extrapolation; between 0
    // and 1 damped (less noise from the tracked poses); 0: off, the mean velocity from a. With a
    // fitted acceleration (RsMotionAnchor::accel_valid) instead ν_tgt = ν_af + trend (t* + Δt/2)
    // R_f_p (a, α) (FittedTrendVelocity: the frame's own pose enters only through ν_af).
    double motion_prior_trend = 0.0;
    // A robust motion prior: Huber on each block's residual norm |e_v|, |e_ω| beyond these
    // thresholds (keyframe unit/s, rad/s): the cost grows linearly there and its information
    // is scaled by k / |e| (IRLS), so where the data clearly disagree with the target (a burst
    // the target does not follow) the prior yields. 0: quadratic (no threshold).
    double motion_prior_huber_v = 0.0;
    double motion_prior_huber_w = 0.0;
    // Fixed-point steps on the row per point and evaluation; 3 are within 0.02 px of the fixed
    // point at 200°/s (rs_projection.h), far below the tracking noise.
    int row_iterations = 3;
    // Steps per evaluation when the rows start from the previous evaluation's (Track carries
    // them from the accepted estimate to each step's evaluation; a level's first evaluation
    // starts cold with row_iterations). 0: every evaluation starts cold.
    int warm_row_iterations = 1;
    // The coarsest pyramid level at which ν is estimated; the levels above it hold ν at its
    // guess and estimate the pose (and affine brightness) only: 6 parameters, a 21-entry H and
    // the steps of the pose-only alignment (the weak velocity directions make the coarse levels
    // take up to twice the steps). Default: every level. 0 makes tracking ~1.3× faster
    // (bench_tracking, BM_TrackFrameAwareVelocityFrom) but, with the velocity prediction held
    // through the coarse levels, bursts of the fast preset land in worse basins (seed 6: ATE
    // 0.11 → 0.24 m); 1–3 are no faster than estimating ν everywhere (freeing it late takes
    // more steps at the finer levels).
    int velocity_coarsest_level = kMaxTrackingLevels - 1;
    // With a motion anchor and the motion prior on (motion_prior_weight_* > 0), the levels
    // coarser than this one tie ν to the pose, ν = ν_cv(T_f_kf) (VelocityFromAnchor): the
    // motion prior's infinite-weight limit, a 6-parameter (8 with affine) problem whose Jacobian
    // is ∂r/∂δ + ∂r/∂ν ∂ν_cv/∂δ (chain rule). Unlike holding ν (velocity_coarsest_level) the
    // velocity follows the pose; the finer levels then estimate ν from ν_cv of the coarse pose.
    // −1: tied at every level; kMaxTrackingLevels − 1: never tied. Without an anchor this has
    // no effect. Under the system's motion prior (1e6, system/options.h) the 12-parameter
    // problem is stiff and the coarse levels took up to 60 LM steps (level 3 of
    // bench_tracking's BM_TrackFrameAwareAnchored); tied they take the pose-only alignment's.
    // Default: never (the system's fast seed-6 ATE was 1–2.5 % worse with any tied levels, fast
    // seed 5 went either way, slow seed 1 was as good or better; README, aware-mode speed).
    int free_velocity_coarsest_level = kMaxTrackingLevels - 1;
    // With a motion anchor and the motion prior on, the levels that estimate ν do so as the
    // deviation from the prior's target, ν = ν_tgt(T_f_kf) + Δ (motion_prior_trend's target
    // where on, VelocityFromAnchor's otherwise), θ = (δ, Δ[, a, b]): the same cost and minimum,
    // the Jacobian and the priors through the chain rule, M = [I, 0; ∂ν_tgt/∂δ, I] (H ← Mᵀ H M,
    // g ← Mᵀ g), and after a step the velocity follows the pose exactly. Under the system's
    // strong prior (1e6) the pose and ν in the original variables form a stiff, strongly coupled
    // pair: Marquardt's damping on their diagonal and the prior's curvature of ν_tgt's
    // nonlinearity kept level 3 of bench_tracking's BM_TrackFrameAwareAnchored at 62 steps.
    // In (δ, Δ) the prior is a diagonal term on Δ alone: that frame takes 3/4/5/8/12 evaluations
    // (levels 0–4) instead of 3/4/4/63/12, the global-shutter tracker's 3/4/5/8/10 (CPU time
    // 3.5× → 2.2× the global-shutter tracker's with the AVX2 kernel). The same minimum: within
    // 0.01 mm of the former estimate (test). Measured in the system (ATE m / lost of 150, run
    // seeds 0/1/2; with this kernel's float rounding, relative vs former): fast s6 0.0658,
    // 0.0704, 0.0709 vs 0.0651, 0.0762, 0.0806; fast s5 0.3609/0, 0.2764/1, 0.2728/1 vs
    // 0.3619/0, 0.2862/1, 0.2798/1 (fast s5 moves between 0.24 and 0.38 with the kernel's float
    // rounding alone: 0.2766/1, 0.2356/1, 0.2756/1 before it); slow s1 0.0069 vs 0.0095, medium
    // 240 s1 0.0291 vs 0.0298 (seed 0, no frame lost). false: ν itself (the former scheme).
    bool velocity_relative_to_target = true;
    // The steps after a level's first evaluation keep its H (the data's Σ w J Jᵀ) and take each
    // evaluation's gradient and cost: the minimum (g = 0) is the same, the kernel skips the
    // normal equations' 78 products per point (pose and velocity), and the steps are quasi-Newton
    // ones. BM_TrackFrameAwareAnchored: 2.2× → 2.0× the global-shutter tracker's CPU time (AVX2),
    // 3/5/5/9/11 evaluations; the same estimate within 0.009 mm on the tests' fast frame. But in
    // the system (ATE m / lost, seeds 0/1/2, with velocity_relative_to_target): fast s6 0.0652,
    // 0.0763, 0.0723 (off: 0.0658, 0.0704, 0.0709), fast s5 0.2480/1, 0.2689/1, 0.3404/0,
    // slow s1 0.0111 (0.0069), medium 240 s1 0.0342 (0.0291): the stopping points move (the
    // level's tests of the cost decrease see other steps), so it stays off. false: H at every
    // evaluation.
    bool hessian_per_level = false;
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

  // The motion prior's target ν_tgt(T_f_kf) and ∂ν_tgt/∂δ: FittedTrendVelocity where
  // Options::motion_prior_trend and the anchor's fitted acceleration say so, else
  // TrendVelocityFromAnchors where the anchor's second frame does, else VelocityFromAnchor.
  // `anchor.dt_s` > 0.
  AnchoredVelocity MotionTarget(const SE3& T_f_kf, const RsMotionAnchor& anchor) const;

  // Normal equations of one level over θ = (δ of T_f_kf, v, ω, a, b): dim 12 or 14; the prior
  // is not included. With `estimate_velocity` false, ν is held: θ = (δ, a, b), dim 6 or 8.
  // Exposed for tests.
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
  // `hessian` false: H is left zero (g, cost and counts as always).
  // With `estimate_velocity` false and `d_nu_d_delta` given, ν is tied to the pose
  // (Options::free_velocity_coarsest_level): θ = (δ, a, b) as when held, but the pose columns
  // are J_δ + J_ν ∂ν/∂δ with `d_nu_d_delta` = ∂ν/∂δ at `T_f_kf` (`velocity` = ν(T_f_kf)).
  NormalEquations Evaluate(const TrackingReferenceLevel& ref, const TrackingFrameLevel& frame,
                           const RowTimeModel& rows, const SE3& T_f_kf, const Vec6& velocity,
                           const AffineBrightness& affine, const RowTimes& row_times = {},
                           bool estimate_velocity = true, const Mat6* d_nu_d_delta = nullptr,
                           bool hessian = true) const;

  const Options& options() const { return options_; }
  void SetMaxFinalCost(double max_final_cost);  // > 0, InputError otherwise

 private:
  Options options_;
};

}  // namespace rsslam
