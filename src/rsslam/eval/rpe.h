// Relative pose error with a fixed delta, as the TUM benchmark's `evaluate_rpe.py --fixed_delta`
// computes it (evo_rpe's error has the same rotation angle; its translation norm is that of the
// conjugate pose and matches on the usual small errors, not to the digit):
//  - for each estimated pose i, j = the estimated pose whose key (time, or position in the file
//    for frames) is closest to key_i + delta; the pair is kept unless j is the last pose;
//  - each estimated stamp is matched to the closest reference stamp (+ offset); the pair is
//    skipped if either is further than the limit (evaluate_rpe.py: twice the median spacing of
//    the reference stamps);
//  - E = (P_j⁻¹ P_i)⁻¹ (Q_j⁻¹ Q_i) with P estimate (translation of P_j⁻¹ P_i times `scale`),
//    Q reference; errors |t(E)| and the angle of R(E).
// evaluate_rpe.py samples 10000 random pairs when there are more; we always use all pairs.
#pragma once

#include <vector>

#include "rsslam/eval/error_stats.h"
#include "rsslam/geometry/trajectory.h"

namespace rsslam::eval {

enum class DeltaUnit { kFrames, kSeconds };

struct RpeOptions {
  double delta = 1.0;  // evaluate_rpe.py --delta default
  DeltaUnit unit = DeltaUnit::kSeconds;
  double offset_s = 0.0;  // added to the estimate's keys
  double scale = 1.0;     // applied to the estimate's relative translations
  // Largest |key_ref − (key_est + offset)| accepted; negative: 2 × median reference spacing.
  double max_ref_key_diff = -1.0;
  void Check() const;
};

struct RpePair {
  size_t est0 = 0, est1 = 0, ref0 = 0, ref1 = 0;
  double trans_m = 0.0, rot_rad = 0.0;
};

struct RpeResult {
  std::vector<RpePair> pairs;
  ErrorStats trans_m;
  ErrorStats rot_deg;
};

// Keys strictly increasing, one per pose. Returns no pairs (n = 0 stats) rather than throwing
// when the trajectories do not overlap enough.
RpeResult ComputeRpe(const std::vector<double>& ref_keys, const Trajectory& ref,
                     const std::vector<double>& est_keys, const Trajectory& est,
                     const RpeOptions& options);

// The index in sorted `v` closest to `t`, found as evaluate_rpe.py's find_closest_index does (a
// bisection that remembers the best element on its path; ties keep the first one seen).
size_t FindClosestIndex(const std::vector<double>& v, double t);

}  // namespace rsslam::eval
