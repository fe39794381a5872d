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
    // LSD-SLAM's Sim3Tracker: levels 4..1, every level started undamped.
    LmSchedule schedule = FinestLevel(1);
    PhotometricWeights weights;    // the Huber threshold acts on both normalised residuals
    int min_depth_residuals = 50;  // lost (diverged) with fewer depth residuals
    int min_photometric_residuals = 50;
    double min_good_fraction = 0.5;
    double max_final_cost = 4.0;
    AffineBrightness affine;  // fixed brightness model cur ≈ a · ref + b
    bool allow_avx2 = true;   // as SE3Tracker::Options
    void Check() const;       // throws InputError
    template <class V>
    void Visit(V& v) {
      v.Group(schedule, "schedule");
      v.Group(weights, "weights");
      v(min_depth_residuals, Opt("min_depth_residuals", "Diverged below this many").Min(8));
      v(min_photometric_residuals, Opt("min_photometric_residuals", "... or these").Min(8));
      v(min_good_fraction, Opt("min_good_fraction", "Lost below this good fraction").Range(0, 1));
      v(max_final_cost, Opt("max_final_cost", "Lost above this mean Huber cost").Above(0));
      v(allow_avx2, Opt("allow_avx2", "Use the AVX2 kernel where the CPU has it"));
    }

   private:
    static LmSchedule FinestLevel(int level) {
      LmSchedule s;
      s.finest_level = level;
      return s;
    }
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
