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

void CandidateOptions::Check() const { CheckOptionRanges(*this, "candidates."); }

void ReciprocalOptions::Check() const { CheckOptionRanges(*this, "reciprocal."); }

void ScaleFreeInitOptions::Check() const {
  tracker.Check();
  recovery.Check();
  CheckOptionRanges(*this, "scale_free_init.");
}

void ConstraintOptions::Check() const {
  candidates.Check();
  reciprocal.Check();
  tracker.Check();
  scale_free_init.Check();
  if (scale_free_init.tracker.schedule.finest_level < tracker.schedule.finest_level)
    throw InputError("", 0, "scale-free init: its finest level must not be below the Sim(3) one");
}

bool ScaleFreeGuess(const KeyframeAlignmentData& a, const KeyframeAlignmentData& b,
                    const Sim3& S_a_b_guess, const ScaleFreeInitOptions& options, Sim3* S_a_b) {
  SE3Tracker tracker(options.tracker);
  // b's middle-row camera for a raw keyframe b (constraints.h).
  const Sim3 S_a_bmid_guess = b.ToMiddleRow(S_a_b_guess);
  const SE3 T_guess(S_a_bmid_guess.so3(), S_a_bmid_guess.translation());  // a's units
  // "Previous pose" identity: the recovery then also tries no relative motion at all (a return
  // to the same place) and half the graph's relative motion.
  const RecoveryOutcome out = TrackWithRecovery(tracker, *a.reference, b.image, T_guess, SE3(),
                                                AffineBrightness{}, options.recovery);
  if (out.result.lost) return false;
  const SE3& T_a_b = out.result.T_kf_f;  // b's camera in a, translation in a's units
  // Each of a's points, moved into b's camera (a's units), against b's inverse depth at its
  // pixel (b's units): s = q_z · D_b, the length of one b unit in a units.
  const int l = options.tracker.schedule.finest_level;
  const TrackingReferenceLevel& ref = a.reference->level(l);
  const DepthMap& db = b.depth.levels[l];
  const PinholeCamera& cam = ref.camera;
  const SE3 T_b_a = T_a_b.Inverse();
  std::vector<double> ratios;
  for (int i = 0; i < ref.num_points; ++i) {
    const Vec3 q = T_b_a * Vec3(ref.x[i], ref.y[i], ref.z[i]);
    if (!(q.z() > 1e-6)) continue;
    const int u = static_cast<int>(std::lround(cam.fx * q.x() / q.z() + cam.cx));
    const int v = static_cast<int>(std::lround(cam.fy * q.y() / q.z() + cam.cy));
    if (u < 0 || v < 0 || u >= db.width || v >= db.height) continue;
    const int j = db.index(u, v);
    if (!UsableIdepth(db, j)) continue;
    ratios.push_back(q.z() * db.idepth[j]);
  }
  if (static_cast<int>(ratios.size()) < options.min_depth_pairs) return false;
  // The median: occlusions and wrong depths on either side are outliers, not noise.
  std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
  const double s = ratios[ratios.size() / 2];
  if (!(s > 0) || !std::isfinite(s)) return false;
  *S_a_b = b.FromMiddleRow(Sim3(T_a_b.so3(), s, T_a_b.translation()));
  return true;
}

KeyframeAlignmentData BuildAlignmentData(const Keyframe& keyframe, const PinholeCamera& camera,
                                         const TrackingReference::Options& reference_options,
                                         int first_level,
                                         std::shared_ptr<const TrackingReference> reference) {
  const ImageF& image = keyframe.frame.image(0);
  if (!reference) {
    reference = std::make_shared<const TrackingReference>(
        TrackingReference::Build(image, keyframe.depth, camera, reference_options, keyframe.rows));
  }
  KeyframeAlignmentData d{
      std::move(reference),
      TrackingFrame::Build(image, camera, reference_options.num_levels, first_level),
      DepthPyramid::Build(keyframe.depth, reference_options.num_levels), SE3(),
      keyframe.rows.moving()};
  if (d.raw_rows) {
    const KeyframeRows rows(keyframe.rows, camera, camera);
    d.T_kf_mid = rows.PoseAtTau(rows.TauOfRow(camera.cy));  // R1 at the middle row
  }
  // The levels below the finest used are not read: a kept copy need not hold them (level 0 is
  // the full-size depth map, 16 bytes per pixel).
  for (int l = 0; l < first_level && l < static_cast<int>(d.depth.levels.size()); ++l) {
    d.depth.levels[l] = DepthMap();
  }
  return d;
}

size_t KeyframeAlignmentData::MemoryBytes() const {
  size_t bytes = reference ? reference->MemoryBytes() : 0;
  for (int l = 0; l < image.num_levels(); ++l) {
    bytes += image.level(l).igg.capacity() * sizeof(float);
  }
  for (const DepthMap& dm : depth.levels) bytes += dm.MemoryBytes();
  return bytes;
}

std::vector<int> SelectCandidates(const std::vector<KeyframePose>& keyframes,
                                  const KeyframePose& new_kf, const CandidateOptions& options,
                                  int near_id_gap) {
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
  int near = 0;
  for (size_t i = 0; i < scored.size() && static_cast<int>(out.size()) < options.max_candidates;
       ++i) {
    const int id = scored[i].second;
    if (std::abs(id - new_kf.id) <= near_id_gap && options.max_near_candidates >= 0 &&
        near++ >= options.max_near_candidates) {
      continue;
    }
    out.push_back(id);
  }
  return out;
}

namespace {

struct Disagreement {
  double translation, rotation_deg, log_scale;
  bool Within(double t, double r_deg, double s) const {
    return translation <= t && rotation_deg <= r_deg && log_scale <= s;
  }
  std::string Describe(const char* what) const {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "%s: %.4f units, %.3f deg, log scale %.4f", what, translation,
                  rotation_deg, log_scale);
    return buf;
  }
};

Disagreement Measure(const Sim3& S_a_b, const Sim3& S_b_a, Vec7* log) {
  const Sim3 loop = S_a_b * S_b_a;  // identity when both agree (a's frame and units)
  *log = loop.Log();
  return {loop.translation().norm(), loop.so3().Log().norm() / kDeg,
          std::abs(std::log(loop.scale()))};
}

// The Sim(3) tracker's information at a given pose (its finest level's Gauss–Newton Hessian,
// transported to the left perturbation of S_ref_cur as in Sim3Tracker::Track).
Mat7 InformationAt(const Sim3Tracker& tracker, const KeyframeAlignmentData& ref,
                   const KeyframeAlignmentData& cur, const Sim3& S_ref_cur) {
  const int l = tracker.options().schedule.finest_level;
  const Sim3 S_cur_ref = S_ref_cur.Inverse();
  const Sim3Tracker::NormalEquations ne =
      tracker.Evaluate(ref.reference->level(l), cur.image.level(l), cur.depth.levels[l], S_cur_ref);
  const Mat7 Ad = S_cur_ref.Adjoint();
  return Ad.transpose() * ne.H * Ad;
}

// The edge from the two directions' estimates and informations (left perturbations of S_a_b
// and of S_b_a respectively).
optim::PoseGraphEdge MakeEdge(int id_a, int id_b, const Sim3& S_a_b, const Mat7& info_a_b,
                              const Sim3& S_b_a, const Mat7& info_b_a, double information_scale) {
  optim::PoseGraphEdge edge;
  edge.from = id_a;
  edge.to = id_b;
  // Midway between the forward estimate and the inverse of the backward one,
  // S_a_b · Exp(−½ ζ) with ζ = Log(S_b_a · S_a_b) (the disagreement seen from b).
  const Vec7 zeta_b = (S_b_a * S_a_b).Log();
  edge.S_from_to = S_a_b * Sim3::Exp(-0.5 * zeta_b);
  // The backward information is for S_b_a' = Exp(ε) S_b_a, i.e. S_a_b' = S_a_b Exp(−ε) =
  // Exp(−Ad(S_a_b) ε) S_a_b: transported with Ad(S_a_b)⁻¹. The two alignments use different
  // points (a's and b's) of the same images, so their sum is taken and then scaled down with
  // everything else (information_scale).
  const Mat7 Ad_inv = S_a_b.Inverse().Adjoint();
  const Mat7 info_b = Ad_inv.transpose() * info_b_a * Ad_inv;
  // The pose graph's residual is the right perturbation e of its measurement,
  // S_a_b = S_meas Exp(e) = Exp(Ad(S_meas) e) S_meas: the left information becomes
  // Ad(S_meas)ᵀ I Ad(S_meas).
  const Mat7 Ad_meas = edge.S_from_to.Adjoint();
  Mat7 info = information_scale * Ad_meas.transpose() * (info_a_b + info_b) * Ad_meas;
  info = 0.5 * (info + info.transpose()).eval();
  info += 1e-9 * info.trace() / 7.0 * Mat7::Identity();
  edge.information = info;
  return edge;
}

}  // namespace

Sim3Constraint ComputeConstraint(int id_a, const KeyframeAlignmentData& a, int id_b,
                                 const KeyframeAlignmentData& b, const Sim3& S_a_b_guess,
                                 const ConstraintOptions& options, bool scale_free_init) {
  const Sim3Tracker tracker(options.tracker);
  const ReciprocalOptions& r = options.reciprocal;
  // The current keyframe's image is seen at its middle row's pose (constraints.h): S_ref_cur is
  // tracked as S_ref_cur · T_cur_mid and moved back.
  const auto track = [&](const KeyframeAlignmentData& ref, const KeyframeAlignmentData& cur,
                         const Sim3& S_ref_cur_guess) {
    Sim3TrackingResult res =
        tracker.Track(*ref.reference, cur.image, cur.depth, cur.ToMiddleRow(S_ref_cur_guess));
    res.S_ref_cur = cur.FromMiddleRow(res.S_ref_cur);
    return res;
  };
  const auto information_at = [&](const KeyframeAlignmentData& ref,
                                  const KeyframeAlignmentData& cur, const Sim3& S_ref_cur) {
    return InformationAt(tracker, ref, cur, cur.ToMiddleRow(S_ref_cur));
  };
  Sim3Constraint c;
  Sim3 fwd_guess = S_a_b_guess, bwd_guess;
  if (scale_free_init) {
    // Both directions initialised on their own, so they are independent all the way (where the
    // graph is no help, the check must be stricter about wrong pairings).
    if (!ScaleFreeGuess(a, b, S_a_b_guess, options.scale_free_init, &fwd_guess) ||
        !ScaleFreeGuess(b, a, fwd_guess.Inverse(), options.scale_free_init, &bwd_guess)) {
      c.rejection = "scale-free initialisation failed";
      return c;
    }
  }
  // Forward: a's points into b's image and depth give S_a_b; backward the other way round.
  c.forward = track(a, b, fwd_guess);
  if (!scale_free_init) {
    if (c.forward.lost) {
      c.rejection = std::string("forward alignment lost: ") + ToString(c.forward.loss);
      return c;
    }
    bwd_guess = c.forward.S_ref_cur.Inverse();
  }
  c.backward = track(b, a, bwd_guess);
  Disagreement sim3_dis{INFINITY, INFINITY, INFINITY};
  if (!c.forward.lost && !c.backward.lost) {
    sim3_dis = Measure(c.forward.S_ref_cur, c.backward.S_ref_cur, &c.reciprocal_error);
    if (sim3_dis.Within(r.max_translation, r.max_rotation_deg, r.max_log_scale)) {
      c.edge = MakeEdge(id_a, id_b, c.forward.S_ref_cur, c.forward.information,
                        c.backward.S_ref_cur, c.backward.information, r.information_scale);
      c.accepted = true;
      return c;
    }
  }
  if (!scale_free_init) {
    c.rejection = c.backward.lost
                      ? std::string("backward alignment lost: ") + ToString(c.backward.loss)
                      : sim3_dis.Describe("reciprocal check failed");
    return c;
  }
  // Far pairs: the two maps were built a loop apart and their depths disagree in detail, which
  // can pull the joint photometric + depth alignment off a correct photometric solution. The
  // SE(3) alignments with the depth-ratio scale are then the measurement, under their own
  // (looser) reciprocal check.
  Vec7 log_sf;
  const Disagreement sf_dis = Measure(fwd_guess, bwd_guess, &log_sf);
  if (!sf_dis.Within(r.loop_max_translation, r.loop_max_rotation_deg, r.loop_max_log_scale)) {
    c.rejection =
        sf_dis.Describe("reciprocal check failed (scale-free)") + "; Sim(3): " +
        (std::isfinite(sim3_dis.translation) ? sim3_dis.Describe("disagree") : std::string("lost"));
    return c;
  }
  c.reciprocal_error = log_sf;
  c.forward.S_ref_cur = fwd_guess;
  c.backward.S_ref_cur = bwd_guess;
  c.edge = MakeEdge(id_a, id_b, fwd_guess, information_at(a, b, fwd_guess), bwd_guess,
                    information_at(b, a, bwd_guess), r.information_scale);
  c.scale_free_measurement = true;
  c.accepted = true;
  return c;
}

}  // namespace rsslam::loop
