// Sim(3) direct alignment of two keyframes for the pose graph (LSD-SLAM's Sim3Tracker): the
// reference keyframe's semi-dense points are warped into the current keyframe with
// q = s R p + t and compared both photometrically (eq. 2.17, normalised as eq. 2.16) and by
// inverse depth against the current keyframe's own map (r_d = 1/q_z − D_cur(u, v), normalised
// by V_cur + (∂r_d/∂D_ref)² V_ref), Huber-weighted, Levenberg–Marquardt coarse to fine.
// The photometric residual fixes rotation and the direction-to-depth ratio; the depth residual
// fixes the relative scale.
//
// Evaluation is one fused, vectorised float pass per level (sim3_kernel.inc), as SE3Tracker's: the
// formulas of photometric_model.h's per-point model, which the tests compare it with. Keyframe
// constraints take several alignments per keyframe (each pair both ways, a few candidates).
#pragma once

#include <array>
#include <vector>

#include "rsslam/geometry/sim3.h"
#include "rsslam/tracking/depth_pyramid.h"
#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_reference.h"

namespace rsslam {

struct Sim3TrackingLevelStats {
  int level = 0;
  int iterations = 0;
  int photometric_residuals = 0, depth_residuals = 0;
  double initial_cost = 0, final_cost = 0;  // mean Huber cost over both residual kinds
};

struct Sim3TrackingResult {
  // Pose of the current keyframe in the reference keyframe: maps current-keyframe points (its
  // map's scale) to reference points (the reference map's scale). The pose-graph edge.
  Sim3 S_ref_cur;
  // Information (inverse covariance) of S_ref_cur for the left perturbation
  // S_ref_cur' = Exp(ε) S_ref_cur, ε = (v, ω, σ): the Gauss–Newton Hessian of the finest level
  // at the solution, transported from the optimised S_cur_ref (see sim3_tracker.cc).
  Mat7 information = Mat7::Zero();
  std::vector<Sim3TrackingLevelStats> levels;          // coarse to fine
  int photometric_residuals = 0, depth_residuals = 0;  // finest level, final pose
  double good_fraction = 0;  // photometric good / (good + bad), as in SE3TrackingResult
  double final_cost = 0;
  bool lost = true;
  TrackingLoss loss = TrackingLoss::kDiverged;
};

class Sim3Tracker {
 public:
  struct Options {
    int coarsest_level = 4;  // LSD-SLAM: SIM3TRACKING_MAX_LEVEL − 1
    int finest_level = 1;    // LSD-SLAM: SIM3TRACKING_MIN_LEVEL
    std::array<int, kMaxTrackingLevels> max_iterations = {5, 20, 50, 100, 100, 100, 100, 100};
    std::array<double, kMaxTrackingLevels> convergence_eps = {
        0.999, 0.9999, 0.99999, 0.99999, 0.99999, 0.99999, 0.99999, 0.99999};
    double step_size_min_sq = 1e-8;
    // The Levenberg–Marquardt schedule of the shared driver (levenberg_marquardt.h; the fields
    // mean what they do in SE3Tracker::Options): LSD-SLAM's Sim3Tracker starts every level
    // undamped and evaluates every step.
    double lambda_initial = 0.0;
    bool predicted_convergence = false;
    double lambda_restart = 0.2;
    double lambda_success_factor = 0.5;
    double lambda_fail_factor = 2.0;
    double two_sigma_i_sq = 16.0;  // eq. 2.16, as SE3Tracker
    double var_weight = 1.0;
    double huber_k = 1.5;               // on both normalised residuals
    double max_diff_constant = 1600.0;  // "good" photometric residual test, as SE3Tracker
    double max_diff_grad_mult = 0.25;
    int min_depth_residuals = 50;  // lost (diverged) with fewer depth residuals
    int min_photometric_residuals = 50;
    double min_good_fraction = 0.5;
    double max_final_cost = 4.0;
    AffineBrightness affine;  // fixed brightness model cur ≈ a · ref + b
    // Evaluate with 8 lanes (AVX2 + FMA) where the CPU has both (checked at run time), else 4
    // (SSE2): the same sums up to float rounding. false is for the tests.
    bool allow_avx2 = true;
    void Check() const;  // throws InputError
  };

  Sim3Tracker();
  explicit Sim3Tracker(const Options& options);

  // `reference`: the reference keyframe's tracking reference; `current_image` and
  // `current_depth`: the current keyframe's pyramids (same camera). Levels finest..coarsest
  // must exist in all three.
  Sim3TrackingResult Track(const TrackingReference& reference, const TrackingFrame& current_image,
                           const DepthPyramid& current_depth, const Sim3& S_ref_cur_guess) const;

  // Normal equations of one level for S_cur_ref (left perturbation), exposed for tests.
  struct NormalEquations {
    Mat7 H = Mat7::Zero();
    Vec7 g = Vec7::Zero();
    double cost_sum = 0;
    int photometric = 0, depth = 0, good = 0;
  };
  NormalEquations Evaluate(const TrackingReferenceLevel& ref, const TrackingFrameLevel& cur,
                           const DepthMap& cur_depth, const Sim3& S_cur_ref) const;
  // The same from the depth level's DepthSamples (made once per level by Track).
  NormalEquations Evaluate(const TrackingReferenceLevel& ref, const TrackingFrameLevel& cur,
                           const AlignedFloats& depth_samples, const Sim3& S_cur_ref) const;
  // (D, V) per pixel of `depth`, D NaN where it holds no usable estimate (UsableIdepth).
  static AlignedFloats DepthSamples(const DepthMap& depth);

  const Options& options() const { return options_; }

 private:
  Options options_;
};

}  // namespace rsslam
