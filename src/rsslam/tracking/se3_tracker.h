// SE(3) direct image alignment of a new frame against a keyframe (LSD-SLAM's SE3Tracker):
// variance-normalised photometric residuals (eqs. 2.15–2.17) with Huber weights, minimised by
// Levenberg–Marquardt on the left perturbation of T_f_kf, coarse to fine over the pyramid,
// forward compositional (the frame's gradients are sampled at the warped points every step).
//
// Optional affine brightness: the residual becomes a I_kf + b − I_f (LSD-SLAM's form), with
// (a, b) estimated jointly with the pose.
//
// Loss is a normal result (SE3TrackingResult::lost with a reason), never an exception.
// Evaluation keeps its scratch on the stack: one tracker may be used by several threads except
// while SetMaxFinalCost runs.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "rsslam/geometry/se3.h"
#include "rsslam/tracking/aligned.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_reference.h"

namespace rsslam {

inline constexpr int kMaxTrackingLevels = 8;

struct AffineBrightness {
  double a = 1.0;  // gain:   frame ≈ a · keyframe + b
  double b = 0.0;  // offset, grey levels
};

// Chains of brightness: with x_y meaning I_x ≈ a · I_y + b, Compose(x_y, y_z) = x_z
// (I_x ≈ a₁ a₂ I_z + a₁ b₂ + b₁) and Inverse(x_y) = y_x (I_y ≈ I_x / a − b / a).
inline AffineBrightness Compose(const AffineBrightness& x_y, const AffineBrightness& y_z) {
  return {x_y.a * y_z.a, x_y.a * y_z.b + x_y.b};
}
inline AffineBrightness Inverse(const AffineBrightness& x_y) {
  return {1.0 / x_y.a, -x_y.b / x_y.a};
}

enum class TrackingLoss {
  kNone,
  kDiverged,         // non-finite pose/cost, or too few points left inside the image
  kTooFewGood,       // good residuals < min_good_per_pixel × pixels of the finest level
  kLowGoodFraction,  // good / (good + bad) < min_good_fraction
  kHighCost,         // final mean Huber cost > max_final_cost (converged to a wrong minimum)
  kBadBrightness,    // estimated gain a outside [min_affine_gain, max_affine_gain]
  kUnexplained,      // residual_to_contrast > max_residual_to_contrast (an unrelated image)
};
const char* ToString(TrackingLoss loss);

struct SE3TrackingLevelStats {
  int level = 0;
  int iterations = 0;       // accepted + rejected LM steps
  int evaluations = 0;      // residual evaluations
  int num_residuals = 0;    // points inside the frame at the final pose
  double initial_cost = 0;  // mean Huber cost of the normalised residuals, at level start
  double final_cost = 0;    // … at level end
  int good = 0, bad = 0;    // at the final pose of this level
  double time_s = 0;        // wall time spent on this level
  double cpu_time_s = 0;    // CPU time of the tracking thread on this level (not inflated by load)
};

struct SE3TrackingResult {
  SE3 T_kf_f;               // pose of the frame in the keyframe (frame → keyframe points)
  AffineBrightness affine;  // estimated (or the guess, when not estimated)
  std::vector<SE3TrackingLevelStats> levels;  // coarse to fine
  int good = 0, bad = 0;     // finest level, final pose (LSD-SLAM's lastGoodCount/BadCount)
  double good_fraction = 0;  // good / (good + bad)
  double point_usage = 0;    // (good + bad) / reference points of the finest level
  double final_cost = 0;     // mean Huber cost at the finest level
  // Mean squared residual over twice the variance of the reference intensities at the finest
  // level: ≈ 1 for an image unrelated to the keyframe (two independent samples of the same
  // texture statistics), ≈ noise / contrast for a correct alignment. Unlike the cost, it does
  // not depend on how much contrast the scene has.
  double residual_to_contrast = 0;
  // Gauss–Newton Hessian Σ w JᵀJ of the finest level at the final pose, for the left
  // perturbation of T_f_kf (6×6; the affine block is dropped).
  Mat6 hessian = Mat6::Zero();
  bool lost = true;
  TrackingLoss loss = TrackingLoss::kDiverged;
};

class SE3Tracker {
 public:
  struct Options {
    int coarsest_level = 4;  // start here (LSD-SLAM: SE3TRACKING_MAX_LEVEL − 1 = 4)
    int finest_level = 0;    // stop here (LSD-SLAM: 1; 0 uses full resolution for accuracy)
    // LM iterations per level, index = level (LSD-SLAM's maxItsPerLvl).
    std::array<int, kMaxTrackingLevels> max_iterations = {5, 20, 50, 100, 100, 100, 100, 100};
    // Stop a level when cost_new / cost_old > this after an accepted step (LSD-SLAM's
    // convergenceEps).
    std::array<double, kMaxTrackingLevels> convergence_eps = {0.999,   0.9999,  0.99999, 0.99999,
                                                              0.99999, 0.99999, 0.99999, 0.99999};
    double step_size_min_sq = 1e-8;  // stop when a rejected step has |δ|² below this
    // Stop a level, without evaluating the step, when the decrease of the cost that the
    // Gauss–Newton model predicts for it is below (1 − convergence_eps) of the cost: the
    // convergence test applied to the model. Saves the final evaluation of each level (and the
    // rejected retries of a converged level) at the price of leaving out that one step.
    // Off by default: on real data the model's prediction is too optimistic (TUM fr3_teddy,
    // first 200 frames: ATE 0.246 m with it, 0.051 m without; the simulator did not show it),
    // and it saves about a fifth of the tracking time (5.1 → 4.1 ms CPU per 640×480 frame).
    bool predicted_convergence = false;
    double lambda_initial = 0.0;         // LM damping at each level start (0 = Gauss–Newton)
    double lambda_restart = 0.2;         // damping after the first rejection from λ = 0
    double lambda_success_factor = 0.5;  // λ ← λ · this after an accepted step (→ 0 below 0.2)
    double lambda_fail_factor = 2.0;     // λ ← λ · this^tries after a rejected one
    // Photometric noise, eq. 2.16: 2σ_I² = two_sigma_i_sq (LSD-SLAM: cameraPixelNoise2 = 4²).
    double two_sigma_i_sq = 16.0;
    double var_weight = 1.0;  // weight of the depth-variance term of eq. 2.16
    double huber_k = 1.5;     // Huber threshold on r/σ (LSD-SLAM: huber_d / 2, huber_d 3)
    // A residual is "good" when r² < max_diff_constant + max_diff_grad_mult |∇I|²
    // (LSD-SLAM: MAX_DIFF_CONSTANT = 40², MAX_DIFF_GRAD_MULT = 0.5²).
    double max_diff_constant = 1600.0;
    double max_diff_grad_mult = 0.25;
    // Loss criteria (LSD-SLAM's defaults):
    double min_in_image_per_pixel = 0.01;  // diverged below this × pixels (…_PIXEL_ABSMIN)
    int min_in_image_absolute = 50;        // …or below this many points
    double min_good_per_pixel = 0.04;      // lost below this × pixels of the finest level
    double min_good_fraction = 0.5;        // lost below this good / (good + bad)
    // Not in LSD-SLAM: LSD-SLAM's loose "good" test (|r| < 40 + …) accepts wrong local minima
    // in strongly textured scenes (good fractions ~0.6 at tens of degrees of error). A final mean
    // Huber cost above this (|r|/σ ≈ 3.4 on average) is reported lost; converged tracks of real
    // sequences sit well below 2.
    double max_final_cost = 4.0;
    // Not in LSD-SLAM: lost when residual_to_contrast exceeds this. Low-contrast textures keep
    // the cost and LSD-SLAM's good fraction low even for an unrelated image; this ratio does
    // not (see SE3TrackingResult::residual_to_contrast).
    double max_residual_to_contrast = 0.6;
    // Evaluate with the AVX2+FMA kernel when the CPU has both (checked at run time; the build
    // keeps the baseline x86-64 flags): the same sums up to float rounding, about twice as fast
    // (640×480, 48.8k points: level-0 evaluation 646 → 316 µs CPU, tracked frame 4.2 → 2.2 ms).
    // false forces the SSE2 kernel (the tests compare both with the double model).
    bool allow_avx2 = true;
    // Estimate (a, b) jointly with the pose (--affine). The system keeps each keyframe's pair
    // against its parent, re-bases the guess at a keyframe change and compares the depth
    // update's intensities in the frame's brightness (depth::StereoBrightness). Measured (ATE m /
    // lost of 150, run seed 0, GS): slow s1 with --exposure-change 0.3 0.0110/0 (0.0657/52
    // before the chain and the stereo brightness; without --affine 0.0476/1). Off by default: on
    // constant exposure the estimated gain settles at 0.94–0.98 (the frame is sampled
    // bilinearly at sub-pixel positions, the keyframe at its pixels: the frame's contrast is
    // lower) and the pose pays for it: slow s1 0.0097 vs 0.0054 without, fast s6 0.0213 vs
    // 0.0041, fast s5 0.1036 vs 0.0024; TUM fr3_teddy seeds 0/1 0.0702/21 lost, 0.0440 vs
    // 0.0269, 0.0186.
    bool estimate_affine = false;
    // With affine estimation a featureless frame is "explained" by a → 0, b = its grey value;
    // a gain outside this range is reported lost.
    double min_affine_gain = 1.0 / 3.0;
    double max_affine_gain = 3.0;
    void Check() const;  // throws InputError
  };

  SE3Tracker();
  explicit SE3Tracker(const Options& options);

  // Aligns `frame` to `reference` from the caller's guess of the frame's pose in the keyframe.
  // The pyramids must cover levels finest_level..coarsest_level and be of the same camera.
  SE3TrackingResult Track(const TrackingReference& reference, const TrackingFrame& frame,
                          const SE3& T_kf_f_guess, const AffineBrightness& affine_guess = {});

  // Normal equations of one level at a pose: H = Σ w JᵀJ, g = Σ w Jᵀ r with J = ∂r/∂θ,
  // θ = (δ ∈ se(3) of T_f_kf, a, b); dim 6 (pose) or 8 (with affine). Exposed for tests.
  struct NormalEquations {
    int dim = 6;
    Eigen::Matrix<double, 8, 8> H = Eigen::Matrix<double, 8, 8>::Zero();
    Eigen::Matrix<double, 8, 1> g = Eigen::Matrix<double, 8, 1>::Zero();
    double cost_sum = 0;  // Σ Huber(r/σ)
    int num_residuals = 0;
    int good = 0, bad = 0;
    double residual_to_contrast = 0;  // as SE3TrackingResult::residual_to_contrast
  };
  NormalEquations Evaluate(const TrackingReferenceLevel& ref, const TrackingFrameLevel& frame,
                           const SE3& T_f_kf, const AffineBrightness& affine) const;

  // Whether this CPU runs the AVX2+FMA evaluation kernel (Options::allow_avx2).
  static bool Avx2KernelAvailable();

  const Options& options() const { return options_; }
  // The loss limit on the final cost adapts to a sequence's noise level (the system raises it
  // from the costs of recent good frames); > 0, InputError otherwise.
  void SetMaxFinalCost(double max_final_cost);

 private:
  Options options_;
};

// SE3Tracker's loss criteria (Options) applied to a finished alignment: sets result->lost and
// result->loss from its good/bad counts, good fraction, affine gain, final cost and
// residual-to-contrast ratio. Shared with the rolling-shutter tracker (rs_se3_tracker.h).
// CPU time consumed by the calling thread, seconds (for the per-level statistics).
double ThreadCpuSeconds();

void ClassifyTrackingLoss(const SE3Tracker::Options& options, int finest_width, int finest_height,
                          SE3TrackingResult* result);

}  // namespace rsslam
