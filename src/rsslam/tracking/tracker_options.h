// The parts of the direct trackers' options that SE3Tracker, RsSE3Tracker and Sim3Tracker share
// (LSD-SLAM's defaults): the Levenberg–Marquardt schedule over the pyramid, the photometric
// residual's weights (eqs. 2.15–2.17) and the loss criteria.
#pragma once

#include <array>

#include "rsslam/util/option_spec.h"

namespace rsslam {

inline constexpr int kMaxTrackingLevels = 8;

// Coarse to fine, per level damped Gauss–Newton steps (levenberg_marquardt.h).
struct LmSchedule {
  int coarsest_level = 4;  // start here (LSD-SLAM: SE3TRACKING_MAX_LEVEL − 1 = 4)
  int finest_level = 0;    // stop here (LSD-SLAM: 1; 0 uses full resolution for accuracy)
  // Iterations per level, index = level (LSD-SLAM's maxItsPerLvl).
  std::array<int, kMaxTrackingLevels> max_iterations = {5, 20, 50, 100, 100, 100, 100, 100};
  // A level stops when cost_new / cost_old exceeds this after an accepted step.
  std::array<double, kMaxTrackingLevels> convergence_eps = {0.999,   0.9999,  0.99999, 0.99999,
                                                            0.99999, 0.99999, 0.99999, 0.99999};
  double step_size_min_sq = 1e-8;  // stop when a rejected step has |δ|² below this
  // Stop a level without evaluating a step whose predicted decrease is below the convergence
  // margin (saves the last evaluation; the model is too optimistic on real images).
  bool predicted_convergence = false;
  double lambda_initial = 0.0;         // damping at each level start (0 = Gauss–Newton)
  double lambda_restart = 0.2;         // damping after the first rejection from λ = 0
  double lambda_success_factor = 0.5;  // λ ← λ · this after an accepted step (→ 0 below restart)
  double lambda_fail_factor = 2.0;     // λ ← λ · this^tries after a rejected one

  void Check() const;  // InputError
  template <class V>
  void Visit(V& v) {
    v(coarsest_level, Opt("coarsest_level", "First pyramid level").Range(0, kMaxTrackingLevels - 1));
    v(finest_level, Opt("finest_level", "Last pyramid level").Range(0, kMaxTrackingLevels - 1));
    v(max_iterations, Opt("max_iterations", "Iterations per level, finest first").Min(0));
    v(convergence_eps, Opt("convergence_eps", "Relative-decrease stop per level").Above(0).Max(1));
    v(step_size_min_sq, Opt("step_size_min_sq", "Stop below this squared step").Min(0));
    v(predicted_convergence, Opt("predicted_convergence", "Stop on the predicted decrease"));
    v(lambda_initial, Opt("lambda_initial", "Damping at a level start").Min(0));
    v(lambda_restart, Opt("lambda_restart", "Damping after the first rejection").Above(0));
    v(lambda_success_factor,
      Opt("lambda_success_factor", "Damping factor after an accepted step").Above(0).Max(1));
    v(lambda_fail_factor, Opt("lambda_fail_factor", "Damping factor after a rejection").Above(1));
  }
};

// The variance-normalised photometric residual and its Huber weights (eqs. 2.15–2.17).
struct PhotometricWeights {
  double two_sigma_i_sq = 16.0;  // 2σ_I² of eq. 2.16 (LSD-SLAM: cameraPixelNoise2 = 4²)
  double var_weight = 1.0;       // weight of the depth-variance term of eq. 2.16
  double huber_k = 1.5;          // Huber threshold on r/σ (LSD-SLAM: huber_d / 2)
  // A residual is "good" when r² < max_diff_constant + max_diff_grad_mult |∇I|² (LSD-SLAM).
  double max_diff_constant = 1600.0;
  double max_diff_grad_mult = 0.25;

  template <class V>
  void Visit(V& v) {
    v(two_sigma_i_sq, Opt("two_sigma_i_sq", "2 sigma_I^2 of eq. 2.16").Unit("grey^2").Above(0));
    v(var_weight, Opt("var_weight", "Weight of the depth variance in eq. 2.16").Min(0));
    v(huber_k, Opt("huber_k", "Huber threshold on r / sigma").Above(0));
    v(max_diff_constant, Opt("max_diff_constant", "Good residual: r^2 below this + ...").Min(0));
    v(max_diff_grad_mult, Opt("max_diff_grad_mult", "... this x |grad I|^2").Min(0));
  }
};

// When an SE(3) alignment counts as lost (LSD-SLAM's criteria and two of our own).
struct LossCriteria {
  double min_in_image_per_pixel = 0.01;  // diverged below this × pixels in the image
  int min_in_image_absolute = 50;        // ... or below this many points
  double min_good_per_pixel = 0.04;      // lost below this × pixels of the finest level
  double min_good_fraction = 0.5;        // lost below this good / (good + bad)
  // A final mean Huber cost above this is a wrong minimum (LSD-SLAM's loose "good" test accepts
  // those in strongly textured scenes).
  double max_final_cost = 4.0;
  // Lost when the residual is as large as the texture's contrast (low-contrast scenes keep the
  // cost low even for an unrelated image; SE3TrackingResult::residual_to_contrast).
  double max_residual_to_contrast = 0.6;

  template <class V>
  void Visit(V& v) {
    v(min_in_image_per_pixel, Opt("min_in_image_per_pixel", "Diverged below this x pixels").Min(0));
    v(min_in_image_absolute, Opt("min_in_image_absolute", "... or this many points").Min(8));
    v(min_good_per_pixel, Opt("min_good_per_pixel", "Lost below this x pixels good").Min(0));
    v(min_good_fraction, Opt("min_good_fraction", "Lost below this good fraction").Range(0, 1));
    v(max_final_cost, Opt("max_final_cost", "Lost above this mean Huber cost").Above(0));
    v(max_residual_to_contrast,
      Opt("max_residual_to_contrast", "Lost above this residual / contrast").Above(0));
  }
};

}  // namespace rsslam
