#include "rsslam/eval/evaluate.h"

#include "rsslam/eval/resample.h"
#include "rsslam/util/error.h"

namespace rsslam::eval {
namespace {

std::vector<double> Keys(const TrajectoryInput& traj, AssociationKind kind) {
  std::vector<double> keys;
  keys.reserve(traj.poses.size());
  for (size_t i = 0; i < traj.poses.size(); ++i) {
    keys.push_back(kind == AssociationKind::kTime ? traj.poses[i].t
                                                  : static_cast<double>(traj.frame_index[i]));
  }
  return keys;
}

void CheckInput(const TrajectoryInput& traj, AssociationKind kind) {
  if (traj.frame_index.size() != traj.poses.size()) {
    throw InputError(traj.name, 0, "expected one frame index per pose");
  }
  if (kind == AssociationKind::kTime && !traj.has_times) {
    throw InputError(traj.name, 0,
                     "has no timestamps (KITTI poses without a times file): associate by index "
                     "or give the times file");
  }
  // Readers guarantee this; callers building inputs in code may not.
  for (size_t i = 1; i < traj.poses.size(); ++i) {
    if (!(traj.poses[i].t > traj.poses[i - 1].t) ||
        traj.frame_index[i] <= traj.frame_index[i - 1]) {
      throw InputError(
          traj.name, 0,
          "expected strictly increasing times and frame indices, not at pose " + std::to_string(i));
    }
  }
}

// Reference poses ref_sel[k] paired with estimated poses est_sel[k].
struct Pairs {
  std::vector<size_t> ref_sel;
  std::vector<SE3> est_sel;
  size_t dropped_outside_span = 0;
};

// The estimate at each reference key: PCHIP-resampled, or the associated estimated poses.
Pairs PairPoses(const TrajectoryInput& ref, const TrajectoryInput& est,
                const std::vector<double>& ref_keys, const std::vector<double>& est_keys,
                const EvalOptions& options) {
  const double offset = options.association == AssociationKind::kTime ? options.time.offset_s : 0.0;
  Pairs pairs;
  if (options.resample == ResampleKind::kPchip) {
    if (est.poses.size() < 2) {
      throw InputError(
          est.name, 0,
          "expected at least 2 poses to interpolate, found " + std::to_string(est.poses.size()));
    }
    // The estimate at reference key k is the estimate's key k − offset.
    std::vector<double> query;
    for (double k : ref_keys) query.push_back(k - offset);
    const ResampledTrajectory rs = ResampleAt(est_keys, est.poses, query);
    pairs.ref_sel = rs.query;
    pairs.est_sel = rs.T_w_c;
    pairs.dropped_outside_span = rs.dropped;
    return pairs;
  }
  const std::vector<Match> m = options.association == AssociationKind::kTime
                                   ? AssociateByTime(ref_keys, est_keys, options.time)
                                   : AssociateByIndex(ref.frame_index, est.frame_index);
  for (const Match& p : m) {
    pairs.ref_sel.push_back(p.ref);
    pairs.est_sel.push_back(est.poses[p.est].T_w_c);
  }
  return pairs;
}

// Per pair, the aligned positions and the translation and rotation errors; then their stats.
void ComputeAbsoluteErrors(const std::vector<SE3>& ref_pose, const Pairs& pairs,
                           const std::vector<double>& ref_keys, EvalResult* r) {
  std::vector<double> rot_deg;
  for (size_t k = 0; k < r->pairs; ++k) {
    const Vec3 p_ref = ref_pose[k].translation();
    const Vec3 p_est = r->S_ref_est * pairs.est_sel[k].translation();  // eq. 3.15
    const SO3 R_err = ref_pose[k].so3().Inverse() * r->S_ref_est.so3() * pairs.est_sel[k].so3();
    r->key.push_back(ref_keys[pairs.ref_sel[k]]);
    r->ref_position.push_back(p_ref);
    r->est_position.push_back(p_est);
    r->error_m.push_back((p_ref - p_est).norm());
    rot_deg.push_back(R_err.Log().norm() * 180.0 / M_PI);
  }
  r->ate_m = ComputeErrorStats(r->error_m);
  r->ate_rot_deg = ComputeErrorStats(rot_deg);
  r->hedborg = ComputeHedborgError(r->ref_position, r->est_position);
}

// The relative pose error at the alignment's scale, with the association's delta unit.
RpeResult ComputeRpeFor(const TrajectoryInput& ref, const TrajectoryInput& est,
                        const std::vector<double>& ref_keys, const std::vector<double>& est_keys,
                        const EvalOptions& options, double scale) {
  RpeOptions rpe = options.rpe;
  rpe.scale = scale;
  if (options.association == AssociationKind::kIndex) {
    // Frame-indexed poses are compared frame to frame; the delta counts estimated poses.
    if (rpe.unit == DeltaUnit::kSeconds) {
      throw InputError("", 0, "with association by index the RPE delta must be in frames");
    }
    rpe.max_ref_key_diff = 0.0;
    rpe.offset_s = 0.0;
  } else {
    rpe.offset_s = options.time.offset_s;
  }
  return ComputeRpe(ref_keys, ref.poses, est_keys, est.poses, rpe);
}

}  // namespace

void EvalOptions::Check() const {
  time.Check();
  if (compute_rpe) rpe.Check();
}

EvalResult Evaluate(const TrajectoryInput& ref, const TrajectoryInput& est,
                    const EvalOptions& options) {
  options.Check();
  CheckInput(ref, options.association);
  CheckInput(est, options.association);
  EvalResult r;
  r.ref_name = ref.name;
  r.est_name = est.name;
  r.ref_poses = ref.poses.size();
  r.est_poses = est.poses.size();
  const std::vector<double> ref_keys = Keys(ref, options.association);
  const std::vector<double> est_keys = Keys(est, options.association);

  const Pairs pairs = PairPoses(ref, est, ref_keys, est_keys, options);
  r.dropped_outside_span = pairs.dropped_outside_span;
  r.pairs = pairs.ref_sel.size();
  if (r.pairs < 3) {
    throw InputError(est.name, 0,
                     "expected at least 3 poses associated with " + ref.name + ", found " +
                         std::to_string(r.pairs) +
                         (options.association == AssociationKind::kTime
                              ? " (check the time offset / --max-dt, or associate by index)"
                              : " (no common frame indices?)"));
  }
  std::vector<SE3> ref_pose;
  for (size_t i : pairs.ref_sel) ref_pose.push_back(ref.poses[i].T_w_c);
  r.alignment = options.alignment;
  r.S_ref_est = AlignTrajectories(options.alignment, pairs.est_sel, ref_pose, est.name, ref.name);
  ComputeAbsoluteErrors(ref_pose, pairs, ref_keys, &r);
  if (options.compute_rpe) {
    r.rpe = ComputeRpeFor(ref, est, ref_keys, est_keys, options, r.S_ref_est.scale());
  }
  return r;
}

double AteRmseM(const Trajectory& ref, const Trajectory& est) {
  TrajectoryInput r{"reference", ref, {}, true}, e{"estimate", est, {}, true};
  for (size_t i = 0; i < r.poses.size(); ++i) r.frame_index.push_back(static_cast<long long>(i));
  for (size_t i = 0; i < e.poses.size(); ++i) e.frame_index.push_back(static_cast<long long>(i));
  EvalOptions options;
  options.compute_rpe = false;
  return Evaluate(r, e, options).ate_m.rmse;
}

}  // namespace rsslam::eval
