// Options of the windowed photometric bundle adjustment (window.h).
#pragma once

#include "rsslam/util/option_spec.h"

namespace rsslam::window {

struct WindowOptions {
  int num_keyframes = 7;  // keyframes in the window; older ones are marginalised
  int num_points = 2000;  // points in the window, spread over its keyframes
  int max_iterations = 6;
  // The photometric energy of one pattern pixel: Huber on the grey-level residual (DSO's 9),
  // weighted by c² / (c² + |∇I_host|²) so that strong edges, where a sub-pixel pose error makes
  // a large residual, do not dominate (DSO's c = 50).
  double huber_grey = 9.0;
  double gradient_c = 50.0;
  // A point's observation in a target is an outlier when its mean pattern energy exceeds this
  // (grey² per pixel): occlusions, specular spots, moving objects.
  double outlier_energy = 144.0;
  // Prior on each point's inverse depth towards the depth filter's estimate, in units of the
  // photometric energy per unit of the filter's variance. It is the window's only scale anchor
  // (its keyframes' scales are held): as one measurement (1) the window's scale wandered between
  // solves; 20 holds it (docs/window.md).
  double depth_prior_weight = 20.0;
  // Candidates: filter estimates with at most this variance relative to their inverse depth²
  // (and the filter's minimum gradient); one point per image cell, the strongest gradient.
  double max_relative_variance = 0.01;
  // Not within the pattern's reach (3 px) of a jump of the filter's inverse depth by more than
  // this ratio: there the strongest gradients are occlusion edges, whose patterns straddle two
  // surfaces and are half occluded in the other keyframes.
  double depth_edge_ratio = 0.1;
  double lambda_initial = 1e-4;  // Levenberg–Marquardt damping (relative to the diagonal)
  // Rolling shutter: each keyframe's velocity is held towards the motion between its neighbours
  // in the window (a central difference), with this deviation in rad/s (and in window units/s
  // times the points' median depth for the translation). Without it, velocities, poses and
  // depths trade off freely (the readout-direction degeneracy of rolling-shutter bundle
  // adjustment, Albl et al. 2016).
  double motion_prior_sigma_rad_s = 0.5;
  // The first window's gauge: the oldest keyframe's pose held by this stiff prior (energy units
  // per unit of its increment) until a marginalisation prior holds it; 0: free (tests of the
  // gauge's null space).
  double gauge_prior_weight = 1e8;
  // The system's check of a solve: the newest keyframe's pose relative to the one before it may
  // differ from the tracking's by at most this rotation and this share of the tracked
  // translation; a window beyond it has diverged and starts again (docs/window.md).
  double max_edge_change_deg = 2.0;
  double max_edge_change_translation = 0.25;
  // Threads of a solve's passes over the points and of moving a keyframe's estimates into its
  // raw rows: the tracking waits for the new keyframe meanwhile, so the second core is free.
  // The results depend on the count, never on the scheduling.
  int num_threads = 2;

  void Check() const;  // InputError
  template <class V>
  void Visit(V& v) {
    v(num_keyframes, Opt("num_keyframes", "Keyframes in the window").Range(2, 20));
    v(num_points, Opt("num_points", "Points in the window").Range(50, 100000));
    v(max_iterations,
      Opt("max_iterations", "Gauss-Newton iterations per optimisation").Range(1, 50));
    v(huber_grey, Opt("huber_grey", "Huber threshold").Unit("grey").Above(0));
    v(gradient_c, Opt("gradient_c", "Gradient weight's c").Unit("grey/px").Above(0));
    v(outlier_energy, Opt("outlier_energy", "Outlier above this mean energy").Above(0));
    v(depth_prior_weight, Opt("depth_prior_weight", "Weight of the filter's depth").Min(0));
    v(max_relative_variance,
      Opt("max_relative_variance", "Candidates' variance over idepth^2 at most").Above(0));
    v(depth_edge_ratio,
      Opt("depth_edge_ratio", "No candidates near inverse-depth jumps of this ratio").Above(0));
    v(lambda_initial, Opt("lambda_initial", "Levenberg-Marquardt damping at start").Min(0));
    v(motion_prior_sigma_rad_s,
      Opt("motion_prior_sigma", "Velocity's deviation from the neighbours' motion")
          .Unit("rad/s")
          .Above(0));
    v(gauge_prior_weight, Opt("gauge_prior_weight", "The first window's gauge prior").Min(0));
    v(max_edge_change_deg,
      Opt("max_edge_change_deg", "A solve may turn the newest edge by at most").Unit("deg").Above(0));
    v(max_edge_change_translation,
      Opt("max_edge_change_translation", "... and move it by at most this share").Above(0));
    v(num_threads, Opt("num_threads", "Threads of a solve's point passes").Range(1, 64));
  }
};

}  // namespace rsslam::window
