// Alternative initial guesses for when tracking from the motion model's prediction fails
// (DSO-style): half and double the predicted motion, no motion, and small rotations around the
// prediction. Each is ranked by a quick alignment on the coarse levels; the best few are then
// tracked fully and the first that is not lost is returned.
#pragma once

#include <vector>

#include "rsslam/tracking/se3_tracker.h"

namespace rsslam {

struct RecoveryOptions {
  double rotation_step_deg = 3.0;  // small rotations tried around the prediction …
  int rotation_rings = 2;          // … at 1..rings × step, about 26 axis directions each
  int coarse_levels = 2;           // levels of the quick ranking alignment (from the coarsest)
  int max_full_tracks = 4;         // full alignments tried, best-ranked first
  void Check() const;              // throws InputError
  template <class V>
  void Visit(V& v) {
    v(rotation_step_deg, Opt("rotation_step_deg", "Rotations tried around the prediction")
                             .Unit("deg")
                             .Above(0)
                             .Below(45));
    v(rotation_rings, Opt("rotation_rings", "... at 1..rings x step").Min(0));
    v(coarse_levels, Opt("coarse_levels", "Levels of the quick ranking alignment").Min(1));
    v(max_full_tracks, Opt("max_full_tracks", "Full alignments tried, best first").Min(1));
  }
};

// The guesses, first the prediction itself. T_kf_f_previous is the previous frame's pose in the
// keyframe, so the predicted motion is T_kf_f_previous⁻¹ T_kf_f_predicted.
std::vector<SE3> AlternativeGuesses(const SE3& T_kf_f_predicted, const SE3& T_kf_f_previous,
                                    const RecoveryOptions& options);

struct RecoveryOutcome {
  SE3TrackingResult result;  // not lost if any guess tracked; else the lowest-cost lost result
  int guess_index = 0;       // index into AlternativeGuesses of the guess returned
  int full_tracks = 0;       // full alignments run (1 when the prediction tracked)
};

// Tracks from the prediction; when that is lost, tries the alternative guesses as above.
RecoveryOutcome TrackWithRecovery(SE3Tracker& tracker, const TrackingReference& reference,
                                  const TrackingFrame& frame, const SE3& T_kf_f_predicted,
                                  const SE3& T_kf_f_previous, const AffineBrightness& affine,
                                  const RecoveryOptions& options);

}  // namespace rsslam
