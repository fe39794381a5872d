// Windowed photometric bundle adjustment (DESIGN.md §5 "Window bundle adjustment"; DSO, Engel et
// al. 2018, with the rolling shutter of DSORS, Schubert et al. 2018): the newest keyframes' poses,
// velocities over the readout and affine brightness, and the inverse depths of points hosted in
// them, optimised jointly on the photometric error (linearize.h) by Levenberg–Marquardt with the
// points eliminated by the Schur complement. A keyframe leaves by marginalisation: its points and
// it are Schur-complemented into a Gaussian prior on the frames that remain, whose Jacobians are
// evaluated at their first estimates from then on, so the prior and the live residuals agree on
// the gauge (FEJ). The depth filter is the candidate stage: points enter with its converged
// estimates, which stay as their priors.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/camera/rolling_shutter.h"
#include "rsslam/map/depth_map.h"
#include "rsslam/window/frame.h"
#include "rsslam/window/linearize.h"
#include "rsslam/window/options.h"
#include "rsslam/window/select.h"

namespace rsslam::window {

struct OptimizeReport {
  double energy_before = 0, energy_after = 0;
  int iterations = 0, residuals = 0, points = 0, active_observations = 0;
};

class Window {
 public:
  // `estimate_velocity`: the frames' velocities are variables (rolling shutter), else held;
  // `estimate_affine`: the affine pairs are variables (with a prior), else held at zero.
  Window(const WindowOptions& options, const PinholeCamera& camera,
         const RollingShutterTiming& timing, bool estimate_velocity, bool estimate_affine);

  int size() const { return static_cast<int>(frames_.size()); }
  const WindowFrame& frame(int i) const { return frames_[i]; }
  WindowFrame& frame(int i) { return frames_[i]; }
  const std::vector<WindowPoint>& points() const { return points_; }
  WindowPoint& point(int i) { return points_[i]; }
  int Find(int keyframe_id) const;  // window index of a keyframe, −1 if absent

  // A keyframe at T_W_k (window units; `scale` turns its units into the window's).
  void AddFrame(int id, double t_s, const SE3& T_W_k, double scale, const ImageF& image,
                const Vec6& velocity = Vec6::Zero());
  // Up to `budget` well-spread points of `depth` (the host's filter estimates, keyframe units)
  // hosted in frame `host`; returns how many were added.
  int AddPoints(int host, const DepthMap& depth, int budget);
  // The points of candidates chosen elsewhere (at pixels of frame `host`'s image).
  int AddPoints(int host, const std::vector<Candidate>& candidates);
  void AddPoint(WindowPoint point);

  OptimizeReport Optimize();
  // The oldest frame and the points it hosts leave into the prior: its Hessian at the first
  // estimates, and its gradient there (kKept: the exact Schur complement of a quadratic energy)
  // or not (kDropped: the prior holds the frames where they were). The window's states are not
  // converged when they leave, and the kept gradient, extrapolated linearly over later windows,
  // pulled the frames away without end (docs/window.md); so the system drops it.
  enum class PriorGradient { kKept, kDropped };
  void MarginalizeOldest(PriorGradient gradient = PriorGradient::kDropped);
  bool has_prior() const { return prior_.active; }
  // The information of frame i+1's pose relative to frame i's, for each i (the tangent (v, ω) of
  // T_i⁻¹ T_i+1's right perturbation, window units): the normal equations with the points
  // eliminated and frame i held, inverted at frame i+1's pose (a relative pose's marginal).
  std::vector<Mat6> ConsecutiveInformation();

  // The points observed in frame i (active there at the last linearisation, not hosted by it)
  // as frame i's first-row camera sees them: a global-shutter view, which is what a rectified
  // keyframe's image and depth are (window/raw_rows.h). Inverse depth in window units.
  struct SeenPoint {
    Eigen::Vector2d pixel;
    double idepth;
  };
  std::vector<SeenPoint> PointsSeenFrom(int i) const;

  // The frames' normal equations of the photometric energy and the prior with the points
  // eliminated (no damping, no frame priors; ConsecutiveInformation's source). Tests: one
  // undamped Gauss–Newton step of the frames for the whole energy; and the Jacobians at the
  // current state for every frame (no FEJ).
  Eigen::MatrixXd ReducedHessian();
  Eigen::VectorXd GaussNewtonStep();
  void ForgetFirstEstimates();

 private:
  // E(x) = bᵀ Δ + ½ Δᵀ H Δ over the frames, Δ = x ⊟ x_fej (every frame it touches is FEJ).
  struct Prior {
    bool active = false;
    Eigen::MatrixXd H;
    Eigen::VectorXd b;  // the gradient at the first estimates
  };

  // The frames' variables, without their images (an LM step taken back restores them).
  struct FrameState {
    SE3 T_W_k;
    Vec6 velocity;
    double a, b;
  };
  std::vector<FrameState> FrameStates() const;
  void SetFrameStates(const std::vector<FrameState>& states);

  // x_f ⊟ x_fej: Log(T_fej⁻¹ T), ν − ν_fej, a − a_fej, b − b_fej (zero for a frame not FEJ).
  static VecF Delta(const WindowFrame& f);
  Eigen::VectorXd Deltas() const;
  static void FixFirstEstimate(WindowFrame* f);
  // The frames' own priors (gauge, affine, motion) of every frame or of `only_frame`, and the
  // marginalisation prior when `with_prior`.
  double FramePriorEnergy(NormalEquations* ne, int only_frame = -1, bool with_prior = true) const;
  // Frame i's motion prior: ν_i against [Log(T_i⁻¹ T_b) − Log(T_i⁻¹ T_a)] / (t_b − t_a), a and b
  // its neighbours in the window (i itself at an end); exact for a constant twist.
  double MotionPriorEnergy(int i, NormalEquations* ne) const;
  void SetMotionPriorWeights();  // from the options and the points' median depth
  double TotalEnergy(NormalEquations* ne) const;
  bool Free(int dim) const;
  FrameDims Collected() const;  // the free dimensions, which the normal equations collect
  Eigen::VectorXd SolveFrames(const NormalEquations& ne, double lambda) const;
  void ApplyStep(const NormalEquations& ne, const Eigen::VectorXd& dx, double lambda);
  void RemoveFrame(int index);

  WindowOptions options_;
  WindowGeometry geometry_;
  bool estimate_velocity_, estimate_affine_;
  std::vector<WindowFrame> frames_;
  std::vector<WindowPoint> points_;
  std::vector<uint64_t> active_;
  double motion_prior_w_ = 0, motion_prior_v_ = 0;  // weights per (rad/s)², (unit/s)²
  Prior prior_;
  SE3 anchor_;  // the oldest frame's pose while no prior holds the gauge
};

}  // namespace rsslam::window
