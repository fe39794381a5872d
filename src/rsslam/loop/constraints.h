// Sim(3) constraints between keyframes for the pose graph (DESIGN.md §5 "Keyframes and graph";
// LSD-SLAM's constraint search without its threads).
//
// A finished keyframe (its depth no longer refined) is aligned with its parent and with
// candidate keyframes near it in pose and view direction. Each pair is aligned in both
// directions with direct Sim(3) alignment (tracking/sim3_tracker.h); the pair becomes a
// pose-graph edge only when the two results agree (reciprocal check): a wrong pairing or a
// converged-to-the-wrong-minimum alignment rarely gives the same relative pose both ways.
//
// A raw rolling-shutter keyframe (Keyframe::rows) is exact as the reference (its points come
// from its row cameras, map/keyframe_rows.h) but the Sim(3) alignment sees its image, as the
// current one, with one pose. Approximation: that pose is the middle row's, T_kf_mid (a single
// pose fitted to rows whose poses change linearly over the readout is about that at the points'
// mean row time); the alignment runs from the guess moved to it, S_ref_cur · T_kf_mid, and its
// estimate is moved back, S_ref_mid · T_kf_mid⁻¹ (a constant on the right: the left-perturbation
// information is unchanged). The depth residual reads the raw keyframe's inverse depth, along
// its row cameras' rays, as the middle row's (millimetres over a readout).
//
// Distances are in the new keyframe's units (its depth is normalised to mean inverse depth 1,
// so one unit ≈ the mean scene depth it sees): scale-free, like every other threshold here.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "rsslam/geometry/sim3.h"
#include "rsslam/map/keyframe.h"
#include "rsslam/optim/pose_graph.h"
#include "rsslam/tracking/depth_pyramid.h"
#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/sim3_tracker.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_recovery.h"
#include "rsslam/tracking/tracking_reference.h"
#include "rsslam/util/option_spec.h"

namespace rsslam::loop {

// What Sim(3) alignment needs of one keyframe, in both roles (reference and current). Its
// depth is final (finished keyframes only), so it can be kept and reused for every constraint
// the keyframe takes part in.
struct KeyframeAlignmentData {
  std::shared_ptr<const TrackingReference> reference;  // its semi-dense points
  TrackingFrame image;                                 // its image pyramid with gradients
  DepthPyramid depth;                                  // its inverse-depth pyramid
  // Its middle row's camera in its first-row frame (identity but for a raw rolling-shutter
  // keyframe): the one pose an alignment against its image sees (above).
  SE3 T_kf_mid;
  bool raw_rows = false;  // a raw rolling-shutter keyframe (T_kf_mid not the identity)
  // S_ref_cur (this keyframe as the current one) moved to its middle row, S_ref_cur · T_kf_mid,
  // and back (unchanged for a global-shutter keyframe).
  Sim3 ToMiddleRow(const Sim3& S_ref_cur) const {
    return raw_rows ? S_ref_cur * Sim3(T_kf_mid) : S_ref_cur;
  }
  Sim3 FromMiddleRow(const Sim3& S_ref_mid) const {
    return raw_rows ? S_ref_mid * Sim3(T_kf_mid.Inverse()) : S_ref_mid;
  }
  size_t MemoryBytes() const;  // heap bytes held (the reference counted in full)
};

// `num_levels` pyramid levels; image and depth levels below `first_level` are left empty (unused
// by the tracker when its finest level is above). `reference`, when given, is the keyframe's
// tracking reference built from its final depth with `reference_options` (the same points the
// build would give: building one is the largest part of the cost); otherwise one is built.
KeyframeAlignmentData BuildAlignmentData(
    const Keyframe& keyframe, const PinholeCamera& camera,
    const TrackingReference::Options& reference_options, int first_level,
    std::shared_ptr<const TrackingReference> reference = nullptr);

struct CandidateOptions {
  // A keyframe is a candidate when its camera centre lies within this distance of the new
  // keyframe's (in the new keyframe's units, ≈ its mean scene depth) ...
  double max_distance = 0.6;
  // ... and the angle between the two optical axes is at most this (views must overlap).
  double max_view_angle_deg = 30.0;
  // Keyframes this close in id to the new one are not candidates (the parent has its own
  // constraint; 1 excludes only the parent).
  int num_recent_excluded = 1;
  // The nearest candidates (distance + angle score) are kept; each costs two alignments.
  int max_candidates = 3;
  // Of those, at most this many near in id (within SelectCandidates' `near_id_gap`): a near
  // keyframe is already tied to the new one through the chain of parent constraints, so more
  // than one adds little but costs as much as a loop candidate (-1: no separate limit).
  int max_near_candidates = 1;
  void Check() const;  // throws InputError
  template <class V>
  void Visit(V& v) {
    v(max_distance, Opt("max_distance", "Candidates within this x mean depth").Above(0));
    v(max_view_angle_deg, Opt("max_view_angle_deg", "... and view angle").Unit("deg").Above(0).Max(180));
    v(num_recent_excluded, Opt("num_recent_excluded", "Newest keyframes left out").Min(1));
    v(max_candidates, Opt("max_candidates", "Candidates per keyframe").Min(0));
    v(max_near_candidates, Opt("max_near_candidates", "... of them near in id (-1: any)").Min(-1));
  }
};

struct KeyframePose {
  int id = 0;
  Sim3 S_w_kf;
};

// Candidate ids for `new_kf` among `keyframes` (the new one may be among them; it is skipped),
// best first: score = distance / max_distance + angle / max_view_angle. Keyframes whose id is
// within `near_id_gap` of the new one's count as near (max_near_candidates).
std::vector<int> SelectCandidates(const std::vector<KeyframePose>& keyframes,
                                  const KeyframePose& new_kf, const CandidateOptions& options,
                                  int near_id_gap = 0);

struct ReciprocalOptions {
  // Forward ∘ backward must be within these of the identity (translation in the first
  // keyframe's units, rotation in degrees, scale as |log s|).
  double max_translation = 0.01;
  double max_rotation_deg = 0.5;
  double max_log_scale = 0.01;
  // Far pairs measured by the scale-free initialisation alone (ComputeConstraint) agree less
  // well (SE(3) alignment without the depth residual, scale from a median ratio); a wrong
  // pairing disagrees by several degrees.
  double loop_max_translation = 0.03;
  double loop_max_rotation_deg = 1.0;
  double loop_max_log_scale = 0.02;
  // The tracker's Gauss–Newton Hessian treats every pixel as independent and is far too
  // confident; the edge information is this fraction of it (the pose graph's robust loss works
  // on whitened residuals, so this sets where it starts to down-weight).
  double information_scale = 1e-3;
  void Check() const;  // throws InputError
  template <class V>
  void Visit(V& v) {
    v(max_translation, Opt("max_translation", "Reciprocal check: translation").Above(0));
    v(max_rotation_deg, Opt("max_rotation_deg", "... rotation").Unit("deg").Above(0));
    v(max_log_scale, Opt("max_log_scale", "... log scale").Above(0));
    v(loop_max_translation, Opt("loop_max_translation", "Loops: translation").Above(0));
    v(loop_max_rotation_deg, Opt("loop_max_rotation_deg", "... rotation").Unit("deg").Above(0));
    v(loop_max_log_scale, Opt("loop_max_log_scale", "... log scale").Above(0));
    v(information_scale, Opt("information_scale", "Edge information scale").Above(0));
  }
};

// For pairs far apart in the graph (loops) the graph's relative pose has drifted, in scale most
// of all (tens of percent over a lap), beyond the Sim(3) alignment's basin. Their guess is
// made scale-free first: SE(3) alignment of b's image to a's points from the graph's rotation and
// translation (with the recovery guesses), then the relative scale of the two maps from the
// depths that pose pairs up.
struct ScaleFreeInitOptions {
  SE3Tracker::Options tracker = [] {
    SE3Tracker::Options o;
    o.schedule.finest_level = 1;  // the alignment data has no level-0 image
    return o;
  }();
  // Rotational drift over a loop reaches ten degrees and more: guesses out to 4 × 4°.
  RecoveryOptions recovery = [] {
    RecoveryOptions o;
    o.rotation_step_deg = 4.0;
    o.rotation_rings = 4;
    return o;
  }();
  int min_depth_pairs = 100;  // fewer points seen with depth in both maps: no guess
  void Check() const;         // throws InputError
  template <class V>
  void Visit(V& v) {
    v.Group(tracker, "tracker", /*flags=*/false);
    v.Group(recovery, "recovery");
    v(min_depth_pairs, Opt("min_depth_pairs", "Points with depth in both maps").Min(8));
  }
};

struct ConstraintOptions {
  CandidateOptions candidates;
  ReciprocalOptions reciprocal;
  Sim3Tracker::Options tracker;
  ScaleFreeInitOptions scale_free_init;
  void Check() const;  // throws InputError
  template <class V>
  void Visit(V& v) {
    v.Group(candidates, "candidates");
    v.Group(reciprocal, "reciprocal");
    v.Group(tracker, "tracker");
    v.Group(scale_free_init, "scale_free_init");
  }
};

struct Sim3Constraint {
  bool accepted = false;
  std::string rejection;        // why not accepted (empty when accepted)
  optim::PoseGraphEdge edge;    // from a to b: S_a_b, with information (valid when accepted)
  Sim3TrackingResult forward;   // reference a, current b: S_a_b
  Sim3TrackingResult backward;  // reference b, current a: S_b_a
  Vec7 reciprocal_error = Vec7::Zero();  // Log(S_a_b · S_b_a)
  // The edge is the scale-free initialisation's (SE(3) alignments + depth-ratio scale), the
  // Sim(3) alignments having failed the check (far pairs only).
  bool scale_free_measurement = false;
};

// Aligns keyframes a (id_a) and b (id_b) both ways from the guess S_a_b (b in a's frame and
// units) and applies the reciprocal check. With `scale_free_init` the guess's scale is not used
// and its rotation and translation only start the SE(3) initialisation (ScaleFreeInitOptions),
// run in both directions independently; when the Sim(3) alignments from there disagree, the
// initialisation's own estimates are the edge if they pass the (looser) loop thresholds.
Sim3Constraint ComputeConstraint(int id_a, const KeyframeAlignmentData& a, int id_b,
                                 const KeyframeAlignmentData& b, const Sim3& S_a_b_guess,
                                 const ConstraintOptions& options, bool scale_free_init = false);

// The scale-free initialisation alone: false when the SE(3) alignment is lost or too few
// points have depth in both maps.
bool ScaleFreeGuess(const KeyframeAlignmentData& a, const KeyframeAlignmentData& b,
                    const Sim3& S_a_b_guess, const ScaleFreeInitOptions& options, Sim3* S_a_b);

}  // namespace rsslam::loop
