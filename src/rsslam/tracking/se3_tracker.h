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
#include "rsslam/tracking/tracker_options.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_reference.h"

namespace rsslam {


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
    LmSchedule schedule;
    PhotometricWeights weights;
    LossCriteria loss;
    // Estimate affine brightness (a, b) jointly with the pose (auto-exposure cameras).
    bool estimate_affine = false;
    // With affine estimation a featureless frame is "explained" by a → 0: a gain outside this
    // range is reported lost.
    double min_affine_gain = 1.0 / 3.0;
    double max_affine_gain = 3.0;
    // The AVX2+FMA kernel where the CPU has it (the same sums up to float rounding, about twice
    // as fast); false forces the SSE2 kernel.
    bool allow_avx2 = true;
    void Check() const;  // throws InputError
    template <class V>
    void Visit(V& v) {
      v.Group(schedule, "schedule");
      v.Group(weights, "weights");
      v.Group(loss, "loss");
      v(estimate_affine, Opt("estimate_affine", "Estimate affine brightness changes while tracking")
                             .Flag("--affine"));
      v(min_affine_gain, Opt("min_affine_gain", "Lost below this brightness gain").Above(0));
      v(max_affine_gain, Opt("max_affine_gain", "Lost above this brightness gain").Above(0));
      v(allow_avx2, Opt("allow_avx2", "Use the AVX2 kernel where the CPU has it"));
    }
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
