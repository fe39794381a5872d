// The trackers' Levenberg–Marquardt scheme (LSD-SLAM's SE3Tracker and Sim3Tracker), one driver for
// SE3Tracker, RsSE3Tracker and Sim3Tracker: coarse to fine over the pyramid; per level a damped
// Gauss–Newton step on the normal equations at the current estimate, accepted when the cost per
// residual decreases (λ then shrinks, and drops to 0 once small), retried with more damping when it
// does not; a level ends on the relative-decrease test (convergence_eps), a rejected step too small
// to matter, or max_iterations (the schedule: fields of the tracker's Options O, named as in
// SE3Tracker::Options). A tracker supplies only what differs — its normal equations ("evaluate": H,
// g and cost at the current estimate, a prior included) and what a step does to its parameters
// ("apply step") — as a problem type P:
//
//   static constexpr int kMaxDim;       // bound on the parameter count (no heap per step)
//   int Dim() const;                    // of the level StartLevel began
//   bool StartLevel(int level);         // evaluate the level at the current estimate; false when
//                                       // too few residuals are left or the cost is not finite
//   void System(MatX* A, VecX* b) const;  // A = H (+ prior information), b = −g (− prior gradient)
//   double CostSum() const;             // Σ Huber (+ prior cost) at the current estimate
//   double DataCost() const;            // Σ Huber / residuals at the current estimate
//   const NE& current() const;          // its residual counts (num_residuals, good, bad)
//   double TryStep(const VecX& delta);  // evaluate estimate ⊞ δ as the candidate: its cost
//                                       // (+ prior) per residual, +∞ when too few residuals
//   void AcceptStep();                  // the candidate becomes the current estimate
//   double StepSizeSq(const VecX& delta) const;  // |δ|² for the too-small-step test, in the
//                                       // units of a pose step (step_size_min_sq)
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_reference.h"
#include "rsslam/util/error.h"
#include "rsslam/util/timer.h"

namespace rsslam {

// The pyramids cover the options' levels and frame and keyframe are of one size; InputError
// naming `who` otherwise.
inline void CheckTrackingInputs(const SE3Tracker::Options& o, const TrackingReference& reference,
                                const TrackingFrame& frame, const std::string& who) {
  if (reference.num_levels() <= o.schedule.coarsest_level || frame.num_levels() <= o.schedule.coarsest_level) {
    throw InputError("", 0, who + ": the pyramids have fewer levels than coarsest_level + 1");
  }
  if (frame.level(0).width != reference.camera().width ||
      frame.level(0).height != reference.camera().height) {
    throw InputError("", 0, who + ": frame and keyframe differ in size");
  }
  for (int l = o.schedule.finest_level; l <= o.schedule.coarsest_level; ++l) {
    if (frame.level(l).empty()) {
      throw InputError("", 0, who + ": frame pyramid lacks level " + std::to_string(l));
    }
  }
}

// Too few points left inside the frame at a level (LSD-SLAM's "diverged" test), or a
// non-finite cost.
inline bool TooFewResiduals(const SE3Tracker::Options& o, const TrackingFrameLevel& level,
                            int num_residuals, double cost_sum) {
  const double need = std::max<double>(o.loss.min_in_image_absolute,
                                       o.loss.min_in_image_per_pixel * level.width * level.height);
  return num_residuals < need || !std::isfinite(cost_sum);
}

// Runs the levels coarsest_level..finest_level, appending their statistics to `levels`. Returns
// false when the alignment diverged (too few residuals at a level start, or a non-finite step);
// the caller reports that as TrackingLoss::kDiverged.
template <class O, class P>
bool RunLevenbergMarquardt(const O& o, P* p, std::vector<SE3TrackingLevelStats>* levels) {
  using MatX = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, P::kMaxDim, P::kMaxDim>;
  using VecX = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, P::kMaxDim, 1>;
  for (int lvl = o.schedule.coarsest_level; lvl >= o.schedule.finest_level; --lvl) {
    const Stopwatch level_time;
    const double level_cpu0 = ThreadCpuSeconds();
    SE3TrackingLevelStats st;
    st.level = lvl;
    ++st.evaluations;
    if (!p->StartLevel(lvl)) {
      levels->push_back(st);
      return false;
    }
    const int dim = p->Dim();  // may differ per level
    double last_cost = p->CostSum() / p->current().num_residuals;
    st.initial_cost = p->DataCost();
    double lambda = o.schedule.lambda_initial;
    bool converged = false;
    MatX A0(dim, dim);
    VecX b(dim);
    for (int it = 0; it < o.schedule.max_iterations[lvl] && !converged; ++it) {
      p->System(&A0, &b);  // the current estimate's: fixed until a step is accepted
      for (int tries = 1;; ++tries) {
        MatX A = A0;
        const double tiny = 1e-12 * std::max(A.diagonal().maxCoeff(), 1e-30);
        for (int d = 0; d < dim; ++d) A(d, d) = A(d, d) * (1.0 + lambda) + tiny;
        const VecX delta = A.ldlt().solve(b);
        if (!delta.allFinite()) {
          ++st.iterations;
          levels->push_back(st);
          return false;
        }
        // Options::predicted_convergence: the Gauss–Newton model predicts the decrease
        // bᵀδ − ½ δᵀA₀δ; below the convergence test's margin the step is not evaluated.
        if (o.schedule.predicted_convergence && b.dot(delta) - 0.5 * delta.dot(A0 * delta) <=
                                           (1.0 - o.schedule.convergence_eps[lvl]) * p->CostSum()) {
          converged = true;
          break;
        }
        ++st.iterations;
        ++st.evaluations;
        const double cost_new = p->TryStep(delta);
        if (cost_new < last_cost) {
          p->AcceptStep();
          converged = cost_new / last_cost > o.schedule.convergence_eps[lvl];
          last_cost = cost_new;
          lambda = lambda <= o.schedule.lambda_restart ? 0.0 : lambda * o.schedule.lambda_success_factor;
          break;
        }
        if (!(p->StepSizeSq(delta) > o.schedule.step_size_min_sq) || tries >= 30) {
          converged = true;
          break;
        }
        lambda = lambda == 0.0 ? o.schedule.lambda_restart : lambda * std::pow(o.schedule.lambda_fail_factor, tries);
      }
    }
    st.final_cost = p->DataCost();
    st.num_residuals = p->current().num_residuals;
    st.good = p->current().good;
    st.bad = p->current().bad;
    st.time_s = level_time.ElapsedSeconds();
    st.cpu_time_s = ThreadCpuSeconds() - level_cpu0;
    levels->push_back(st);
  }
  return true;
}

// The quality fields of a finished alignment from the finest level's normal equations `ne`
// (good/bad counts, usage, cost, residual-to-contrast, the pose block of H), then the loss
// criteria (ClassifyTrackingLoss). result->levels must be filled.
template <class NE>
void FinishTrackingResult(const SE3Tracker::Options& o, const TrackingReference& reference,
                          const TrackingFrame& frame, const NE& ne, SE3TrackingResult* result) {
  const TrackingFrameLevel& fine = frame.level(o.schedule.finest_level);
  result->good = ne.good;
  result->bad = ne.bad;
  result->good_fraction = ne.num_residuals > 0 ? double(ne.good) / ne.num_residuals : 0.0;
  const int ref_points = reference.level(o.schedule.finest_level).num_points;
  result->point_usage = ref_points > 0 ? double(ne.num_residuals) / ref_points : 0.0;
  result->final_cost = result->levels.back().final_cost;
  result->residual_to_contrast = ne.residual_to_contrast;
  result->hessian = ne.H.template topLeftCorner<6, 6>();
  ClassifyTrackingLoss(o, fine.width, fine.height, result);
}

}  // namespace rsslam
