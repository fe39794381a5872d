// Comparing one estimated trajectory with a reference: the whole of thesis §3.2 "Trajectory
// comparison" plus the ATE / RPE figures of evo and the TUM benchmark, in one call.
//
//   pairs     by time (associate.py) or frame index — or, with PCHIP, the estimate resampled
//             at the reference's times / indices (no extrapolation; dropped keys are counted);
//   align     S_ref_est by Horn's method (sim3 / se3), first-frame, or none (alignment.h);
//   errors    ATE: |t_ref − S t_est| per pair (evo_ape translation part, evaluate_ate.py), the
//             rotation angle of R_refᵀ R R_est per pair, Hedborg's ε (eq. 3.16) and ε / L_ref;
//             RPE on the full trajectories (rpe.h), the estimate's translations scaled by s.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rsslam/eval/alignment.h"
#include "rsslam/eval/association.h"
#include "rsslam/eval/error_stats.h"
#include "rsslam/eval/hedborg.h"
#include "rsslam/eval/rpe.h"
#include "rsslam/geometry/sim3.h"
#include "rsslam/geometry/trajectory.h"

namespace rsslam::eval {

// A trajectory to compare; apps/ fills it from a file.
struct TrajectoryInput {
  std::string name;                    // file name, for messages and tables
  Trajectory poses;                    // strictly increasing t when has_times
  std::vector<long long> frame_index;  // strictly increasing, one per pose
  bool has_times = true;
};

enum class AssociationKind { kTime, kIndex };
enum class ResampleKind {
  kNone,   // pairs are existing poses (association)
  kPchip,  // the estimate is interpolated at every reference key (thesis §3.2)
};

struct EvalOptions {
  AssociationKind association = AssociationKind::kTime;
  TimeAssociationOptions time;  // max_dt_s (0.02 s) and offset_s, for kTime
  ResampleKind resample = ResampleKind::kNone;
  AlignmentKind alignment = AlignmentKind::kSim3;  // monocular runs have no metric scale
  bool compute_rpe = true;
  RpeOptions rpe;  // delta 1 s by default; offset and scale are filled in by Evaluate
  void Check() const;
};

struct EvalResult {
  std::string ref_name, est_name;
  std::string label;  // the estimate's row label for tables and plots; empty: its file name
  size_t ref_poses = 0, est_poses = 0;
  size_t pairs = 0;
  size_t dropped_outside_span = 0;  // PCHIP: reference keys the estimate does not cover
  AlignmentKind alignment = AlignmentKind::kNone;
  Sim3 S_ref_est;    // applied to the estimate
  ErrorStats ate_m;  // translation
  ErrorStats ate_rot_deg;
  HedborgError hedborg;
  std::optional<RpeResult> rpe;
  // Per pair, for plots and JSON: key (s or frame), reference and aligned estimated positions,
  // translation error.
  std::vector<double> key;
  std::vector<Vec3> ref_position, est_position;
  std::vector<double> error_m;
};

// InputError when the data cannot be compared: fewer than 3 pairs, time association without
// times, collinear positions for sim3 / se3, fewer than 2 estimated poses for PCHIP.
EvalResult Evaluate(const TrajectoryInput& ref, const TrajectoryInput& est,
                    const EvalOptions& options);

// ATE RMSE (m) of `est` against `ref` with the default options (time association, Sim(3)
// alignment), no RPE: the one number tests and benchmarks compare.
double AteRmseM(const Trajectory& ref, const Trajectory& est);

}  // namespace rsslam::eval
