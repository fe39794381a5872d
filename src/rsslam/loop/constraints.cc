#include "rsslam/loop/constraints.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include "rsslam/util/error.h"

namespace rsslam::loop {

namespace {
constexpr double kDeg = M_PI / 180.0;

// The camera's optical axis in world coordinates.
Vec3 ViewDirection(const Sim3& S_w_kf) { return S_w_kf.so3() * Vec3(0, 0, 1); }
}  // namespace

void CandidateOptions::Check() const {
  if (!(max_distance > 0)) throw InputError("", 0, "loop candidates: max_distance must be > 0");
  if (!(max_view_angle_deg > 0 && max_view_angle_deg <= 180))
    throw InputError("", 0, "loop candidates: max_view_angle_deg must be in (0, 180]");
  if (num_recent_excluded < 1)
    throw InputError("", 0, "loop candidates: num_recent_excluded must be >= 1 (the parent)");
  if (max_candidates < 0) throw InputError("", 0, "loop candidates: max_candidates must be >= 0");
}

void ReciprocalOptions::Check() const {
  if (!(max_translation > 0) || !(max_rotation_deg > 0) || !(max_log_scale > 0))
    throw InputError("", 0, "reciprocal check: thresholds must be > 0");
  if (!(information_scale > 0))
    throw InputError("", 0, "reciprocal check: information_scale must be > 0");
}

void ConstraintOptions::Check() const {
  candidates.Check();
  reciprocal.Check();
  tracker.Check();
}

KeyframeAlignmentData BuildAlignmentData(const Keyframe& keyframe, const PinholeCamera& camera,
                                         const TrackingReference::Options& reference_options,
                                         int first_level) {
  const ImageF& image = keyframe.frame.image(0);
  KeyframeAlignmentData d{
      TrackingReference::Build(image, keyframe.depth, camera, reference_options),
      TrackingFrame::Build(image, camera, reference_options.num_levels, first_level),
      DepthPyramid::Build(keyframe.depth, reference_options.num_levels)};
  return d;
}

std::vector<int> SelectCandidates(const std::vector<KeyframePose>& keyframes,
                                  const KeyframePose& new_kf, const CandidateOptions& options) {
  // Distances in the new keyframe's units: its Sim(3) scale maps them to world units.
  const double unit = new_kf.S_w_kf.scale();
  const Vec3 c_new = new_kf.S_w_kf.translation();
  const Vec3 dir_new = ViewDirection(new_kf.S_w_kf);
  const double cos_max = std::cos(options.max_view_angle_deg * kDeg);
  std::vector<std::pair<double, int>> scored;
  for (const KeyframePose& kf : keyframes) {
    if (kf.id == new_kf.id || std::abs(kf.id - new_kf.id) <= options.num_recent_excluded) continue;
    const double dist = (kf.S_w_kf.translation() - c_new).norm() / unit;
    if (!(dist <= options.max_distance)) continue;
    const double cos_angle = std::clamp(ViewDirection(kf.S_w_kf).dot(dir_new), -1.0, 1.0);
    if (!(cos_angle >= cos_max)) continue;
    const double angle_deg = std::acos(cos_angle) / kDeg;
    const double score = dist / options.max_distance + angle_deg / options.max_view_angle_deg;
    scored.emplace_back(score, kf.id);
  }
  // Ties broken by id: the order (and so the run) is deterministic.
  std::sort(scored.begin(), scored.end());
  std::vector<int> out;
  for (size_t i = 0; i < scored.size() && static_cast<int>(i) < options.max_candidates; ++i) {
    out.push_back(scored[i].second);
  }
  return out;
}

Sim3Constraint ComputeConstraint(int id_a, const KeyframeAlignmentData& a, int id_b,
                                 const KeyframeAlignmentData& b, const Sim3& S_a_b_guess,
                                 const ConstraintOptions& options) {
  const Sim3Tracker tracker(options.tracker);
  Sim3Constraint c;
  // Forward: a's points into b's image and depth give S_a_b; backward the other way round.
  c.forward = tracker.Track(a.reference, b.image, b.depth, S_a_b_guess);
  if (c.forward.lost) {
    c.rejection = std::string("forward alignment lost: ") + ToString(c.forward.loss);
    return c;
  }
  c.backward = tracker.Track(b.reference, a.image, a.depth, c.forward.S_ref_cur.Inverse());
  if (c.backward.lost) {
    c.rejection = std::string("backward alignment lost: ") + ToString(c.backward.loss);
    return c;
  }
  const Sim3 S_a_b = c.forward.S_ref_cur;
  const Sim3 S_b_a = c.backward.S_ref_cur;
  const Sim3 loop = S_a_b * S_b_a;  // identity when both agree (a's frame and units)
  c.reciprocal_error = loop.Log();
  const ReciprocalOptions& r = options.reciprocal;
  const double dt = loop.translation().norm();
  const double dr = loop.so3().Log().norm() / kDeg;
  const double ds = std::abs(std::log(loop.scale()));
  if (!(dt <= r.max_translation && dr <= r.max_rotation_deg && ds <= r.max_log_scale)) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "reciprocal check failed: %.4f units, %.3f deg, log scale %.4f",
                  dt, dr, ds);
    c.rejection = buf;
    return c;
  }
  // The edge: midway between the forward estimate and the inverse of the backward one,
  // S_a_b · Exp(−½ ζ) with ζ = Log(S_b_a · S_a_b) (the disagreement seen from b).
  const Vec7 zeta_b = (S_b_a * S_a_b).Log();
  c.edge.from = id_a;
  c.edge.to = id_b;
  c.edge.S_from_to = S_a_b * Sim3::Exp(-0.5 * zeta_b);
  // The forward information is for the left perturbation of S_a_b; the backward one for
  // S_b_a' = Exp(ε) S_b_a, i.e. S_a_b' = S_a_b Exp(−ε) = Exp(−Ad(S_a_b) ε) S_a_b: transported
  // with Ad(S_a_b)⁻¹. The two alignments use different points (a's and b's) of the same images,
  // so their sum is taken and then scaled down with everything else (information_scale).
  const Mat7 Ad_inv = S_a_b.Inverse().Adjoint();
  const Mat7 info_b = Ad_inv.transpose() * c.backward.information * Ad_inv;
  // The pose graph's residual is the right perturbation e of its measurement,
  // S_a_b = S_meas Exp(e) = Exp(Ad(S_meas) e) S_meas: the left information becomes
  // Ad(S_meas)ᵀ I Ad(S_meas).
  const Mat7 Ad_meas = c.edge.S_from_to.Adjoint();
  Mat7 info =
      r.information_scale * Ad_meas.transpose() * (c.forward.information + info_b) * Ad_meas;
  info = 0.5 * (info + info.transpose()).eval();
  info += 1e-9 * info.trace() / 7.0 * Mat7::Identity();
  c.edge.information = info;
  c.accepted = true;
  return c;
}

}  // namespace rsslam::loop
