#include "rsslam/system/system.h"

#include <algorithm>
#include <cmath>

#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/init.h"
#include "rsslam/depth/keyframe_selection.h"
#include "rsslam/depth/propagate.h"
#include "rsslam/loop/constraints.h"
#include "rsslam/rs/motion.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_recovery.h"
#include "rsslam/util/error.h"
#include "rsslam/util/timer.h"

namespace rsslam::system {
namespace {

// Fraction of pixels (on every second row and column) whose central-difference gradient
// magnitude reaches `min_gradient` grey levels per pixel: the pixels direct tracking and depth
// estimation can use.
double TexturedFraction(const ImageF& image, float min_gradient) {
  const int w = image.width(), h = image.height();
  int64_t textured = 0, total = 0;
  const float min_sq = 4.0f * min_gradient * min_gradient;  // (2 · g)², central differences
  for (int y = 1; y + 1 < h; y += 2) {
    const float* up = image.row(y - 1);
    const float* row = image.row(y);
    const float* down = image.row(y + 1);
    for (int x = 1; x + 1 < w; x += 2) {
      const float gx = row[x + 1] - row[x - 1], gy = down[x] - up[x];
      textured += gx * gx + gy * gy >= min_sq;
      ++total;
    }
  }
  return total > 0 ? static_cast<double>(textured) / total : 0.0;
}

}  // namespace

struct System::KeyframeSlot {
  int id = 0;
  double t_s = 0;
  Keyframe kf;
  std::unique_ptr<TrackingReference> reference;  // rebuilt lazily after depth changes
  bool reference_dirty = true;
  int parent = -1;         // id of the keyframe it was made from (-1: the first)
  int odometry_edge = -1;  // index into edges_ of the edge parent → this (-1: none)
  bool finished = false;   // its Sim(3) constraints were searched (depth final)
  int depth_updates = 0;   // frames that refined its depth
  bool rectified = false;  // its image was rectified (RS modes)
};

System::System(const SystemOptions& options) : options_(options), tracker_(options.tracking) {
  options_.Check();
}

System::~System() = default;

void System::AddObserver(Observer* observer) {
  RSSLAM_CHECK(observer != nullptr);
  observers_.push_back(observer);
}

void System::Notify(const FrameResult& r) {
  RecordFrame(r);
  for (Observer* o : observers_) o->OnFrame(r);
}

void System::RecordFrame(const FrameResult& r) {
  if (!r.tracked()) return;
  FrameRecord rec;
  rec.t_s = r.t_s;
  rec.keyframe = -1;
  rec.T = r.T_w_c;
  for (int i = 0; i < static_cast<int>(keyframes_.size()); ++i) {
    if (keyframes_[i]->id == r.keyframe_id) {
      rec.keyframe = i;
      // T_kf_f = S_w_kf⁻¹ T_w_c, in the keyframe's units (its scale applied to the translation).
      const Sim3 S_kf_f = keyframes_[i]->kf.S_w_kf.Inverse() * Sim3(r.T_w_c);
      rec.T = SE3(S_kf_f.so3(), S_kf_f.translation());
      break;
    }
  }
  frame_records_.push_back(rec);
}

SE3 System::WorldPose(const KeyframeSlot& slot, const SE3& T_kf_f) const {
  return (slot.kf.S_w_kf * Sim3(T_kf_f)).ToSE3();
}

const TrackingReference& System::Reference(KeyframeSlot& slot) {
  if (slot.reference_dirty || !slot.reference) {
    slot.reference = std::make_unique<TrackingReference>(TrackingReference::Build(
        slot.kf.frame.image(0), slot.kf.depth, options_.camera, options_.reference));
    slot.reference_dirty = false;
  }
  return *slot.reference;
}

FrameResult System::Initialise(int64_t index, double t_s, const ImageF& image) {
  auto slot = std::make_unique<KeyframeSlot>();
  slot->id = static_cast<int>(keyframes_.size());
  slot->t_s = t_s;
  slot->kf.frame = Frame::Build(static_cast<int>(index), t_s, image, options_.camera,
                                options_.reference.num_levels);
  slot->kf.depth.Reset(image.width(), image.height());
  // LSD-SLAM's random initialisation: reproducible from the seed; the run-to-run variation of
  // the stability experiment (thesis eqs. 3.6–3.7) comes from here.
  depth::InitRandomDepth(options_.seed, options_.depth.init, options_.depth.stereo.min_gradient,
                         &slot->kf);
  // The first keyframe defines the world frame (at the last written pose after a re-init).
  slot->kf.S_w_kf = Sim3(last_T_w_c_);
  keyframes_.push_back(std::move(slot));
  current_ = static_cast<int>(keyframes_.size()) - 1;
  ++stats_.keyframes;
  have_last_ = true;
  have_prev_ = false;
  last_T_kf_f_ = SE3();
  last_t_s_ = t_s;
  frames_since_init_ = 0;
  recent_costs_.clear();
  recent_T_w_c_.clear();
  RememberPose(t_s, last_T_w_c_);
  affine_ = AffineBrightness{};

  FrameResult r;
  r.index = index;
  r.t_s = t_s;
  r.state = FrameState::kInitialised;
  r.T_w_c = last_T_w_c_;
  r.keyframe_id = keyframes_[current_]->id;
  r.new_keyframe = true;
  r.good_fraction = 1.0;
  ++stats_.tracked;
  for (Observer* o : observers_) o->OnKeyframe(r.keyframe_id, t_s, keyframes_[current_]->kf.S_w_kf);
  return r;
}

SE3 System::PredictPose(double t_s) const {
  if (!have_last_) return SE3();
  if (!have_prev_ || !(last_t_s_ > prev_t_s_)) return last_T_kf_f_;
  // Constant velocity: the last inter-frame motion, scaled to this frame's time step.
  const Vec6 xi = (prev_T_kf_f_.Inverse() * last_T_kf_f_).Log();
  const double ratio = (t_s - last_t_s_) / (last_t_s_ - prev_t_s_);
  return last_T_kf_f_ * SE3::Exp(std::clamp(ratio, 0.0, 4.0) * xi);
}

void System::SetKnownMotion(std::function<SE3(double)> T_w_c_at, double plane_depth) {
  RSSLAM_CHECK(plane_depth > 0);
  known_T_w_c_at_ = std::move(T_w_c_at);
  known_plane_depth_ = plane_depth;
}

ImageF System::RectifyWithKnownMotion(const ImageF& raw, double t_s) const {
  rs::RectifierOptions ro = options_.rolling_shutter.rectifier;
  if (options_.rolling_shutter.mode == RollingShutterMode::kRectifyRotation) {
    ro.model = rs::RectifyModel::kRotation;
  }
  ro.plane_depth = known_plane_depth_;
  const double t_end = t_s + options_.timing.readout_s;  // the last exposed row
  const rs::IntraFrameMotion motion(t_s, known_T_w_c_at_(t_s), t_end, known_T_w_c_at_(t_end));
  const rs::RowWarp warp(options_.camera, options_.timing, motion, t_s, ro);
  ImageF out;
  rs::RectifyImage(raw, warp, &out);
  return out;
}

ImageF System::Rectify(const ImageF& raw, double t_s, const SE3& T_kf_f) const {
  if (known_T_w_c_at_) return RectifyWithKnownMotion(raw, t_s);
  const KeyframeSlot& slot = *keyframes_[current_];
  const RollingShutterOptions& rso = options_.rolling_shutter;
  rs::RectifierOptions ro = rso.rectifier;
  // During the bootstrap the map is the random initial depth: the tracked translation has neither
  // a meaningful direction nor scale (measured on the simulator: cosine to the true velocity
  // ≈ 0), while the rotation is already roughly right. Rectify with the rotation only until then.
  const bool bootstrap = frames_since_init_ < options_.bootstrap_frames;
  ro.model = (rso.mode == RollingShutterMode::kRectifyRotation || bootstrap)
                 ? rs::RectifyModel::kRotation
                 : rs::RectifyModel::kRotationTranslation;
  // The velocity source anchors at the oldest tracked frame within a window. The poses of
  // rectified frames depend on the rectification, and a velocity over one frame interval closes
  // that loop with a gain of about t_r / (2 Δt) ≈ 0.5; during the bootstrap, when the poses come
  // from the random depth, that diverged on the simulator (the rate grew ~2.6× per frame within
  // ten frames), so the bootstrap uses a window of a few frames, which divides the gain. After
  // it a one-frame window follows the rotation bursts of hand-held motion (a four-frame window
  // lost the fast sequence in its first burst).
  const double window_s = bootstrap ? rso.bootstrap_velocity_window_s : rso.velocity_window_s;
  const StampedPose* anchor = nullptr;
  for (const StampedPose& p : recent_T_w_c_) {
    if (p.t < t_s && t_s - p.t <= window_s) {
      anchor = &p;
      break;
    }
  }
  if (anchor == nullptr && !recent_T_w_c_.empty() && recent_T_w_c_.back().t < t_s) {
    anchor = &recent_T_w_c_.back();
  }
  const rs::IntraFrameMotion predicted =
      (rso.motion == RsMotionSource::kVelocity && anchor != nullptr)
          ? rs::IntraFrameMotion::FromVelocity(
                anchor->t, (slot.kf.S_w_kf.Inverse() * Sim3(anchor->T_w_c)).ToSE3(), t_s, T_kf_f)
          : rs::IntraFrameMotion::FromKeyframe(slot.t_s, t_s, T_kf_f);
  // The translation model's plane at the keyframe's mean depth (1 after normalisation).
  const float mean_idepth = depth::MeanIdepth(slot.kf.depth);
  ro.plane_depth = ro.plane_depth / std::max(1e-3f, mean_idepth);
  const rs::RowWarp warp(options_.camera, options_.timing, predicted, t_s, ro);
  ImageF out;
  rs::RectifyImage(raw, warp, &out);
  return out;
}

double System::CostLimit() const {
  double limit = options_.tracking.max_final_cost;
  if (recent_costs_.empty()) return limit;
  std::vector<double> sorted(recent_costs_.begin(), recent_costs_.end());
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  return std::max(limit, options_.loss.max_cost_over_median * sorted[sorted.size() / 2]);
}

void System::RememberCost(double final_cost) {
  if (!std::isfinite(final_cost)) return;
  recent_costs_.push_back(final_cost);
  while (static_cast<int>(recent_costs_.size()) > options_.loss.cost_history_frames) {
    recent_costs_.pop_front();
  }
}

void System::RememberPose(double t_s, const SE3& T_w_c) {
  recent_T_w_c_.push_back({t_s, T_w_c});
  while (recent_T_w_c_.size() > 16) recent_T_w_c_.pop_front();
}

void System::AcceptPose(double t_s, const SE3& T_kf_f) {
  if (have_last_) {
    prev_T_kf_f_ = last_T_kf_f_;
    prev_t_s_ = last_t_s_;
    have_prev_ = true;
  }
  last_T_kf_f_ = T_kf_f;
  last_t_s_ = t_s;
  have_last_ = true;
}

void System::MakeKeyframe(const ImageF& image, double t_s, const SE3& T_kf_f,
                          const SE3TrackingResult& tracking) {
  Stopwatch watch;
  const KeyframeSlot& old = *keyframes_[current_];
  auto slot = std::make_unique<KeyframeSlot>();
  slot->id = static_cast<int>(keyframes_.size());
  slot->t_s = t_s;
  slot->kf.frame =
      Frame::Build(slot->id, t_s, image, options_.camera, options_.reference.num_levels);
  const float s = depth::MakeKeyframeDepth(old.kf, T_kf_f.Inverse(), options_.depth, &slot->kf);
  slot->kf.S_w_kf = depth::ApplyIdepthScale(old.kf.S_w_kf * Sim3(T_kf_f), s);

  // Odometry edge old → new for the pose graph, weighted by the tracking Hessian (translation and
  // rotation) and a scale weight of the same order as the translation's.
  optim::PoseGraphEdge edge;
  edge.from = old.id;
  edge.to = slot->id;
  edge.S_from_to = old.kf.S_w_kf.Inverse() * slot->kf.S_w_kf;
  Mat7 info = Mat7::Identity();
  const Mat6 H = tracking.hessian;
  if (H.allFinite() && H.trace() > 0) {
    info.block<6, 6>(0, 0) = H / std::max(1.0, H.trace() / 6.0) * 1e4 + 1e-6 * Mat6::Identity();
    info(6, 6) = info.block<3, 3>(0, 0).trace() / 3.0;
  }
  edge.information = info;
  slot->parent = old.id;
  slot->odometry_edge = static_cast<int>(edges_.size());
  edges_.push_back(edge);
  ++stats_.graph_edges;

  // Release the old keyframe's gradients: it is no longer refined (memory stays bounded by the
  // keyframe images and depth maps).
  keyframes_[current_]->kf.frame.ReleaseGradients();
  KeyframeSlot& finished = *keyframes_[current_];
  // ... and its tracking reference (8 floats per semi-dense point and level): only the current
  // keyframe is tracked against, and relocalisation rebuilds a candidate's reference on demand.
  finished.reference.reset();
  keyframes_.push_back(std::move(slot));
  current_ = static_cast<int>(keyframes_.size()) - 1;
  ++stats_.keyframes;
  stats_.times.keyframe_s += watch.ElapsedSeconds();
  // The old keyframe's depth is final now: its constraints, then (maybe) a graph solve that
  // moves keyframe world poses, the new one's with them. Poses relative to the current keyframe
  // (T_kf_f, the motion model) stay valid.
  FinishKeyframe(finished);
  watch.Restart();

  // The motion model moves into the new keyframe's frame and units (lengths / s).
  const SE3 T_new_old = T_kf_f.Inverse();
  auto to_new = [&](const SE3& T_old_x) {
    SE3 T = T_new_old * T_old_x;
    T.translation() /= s;
    return T;
  };
  prev_T_kf_f_ = to_new(prev_T_kf_f_);
  last_T_kf_f_ = SE3();  // this frame is the keyframe
  stats_.times.keyframe_s += watch.ElapsedSeconds();
  for (Observer* o : observers_) {
    o->OnKeyframe(keyframes_[current_]->id, t_s, keyframes_[current_]->kf.S_w_kf);
  }
}

bool System::TryRelocalise(int64_t index, double t_s, const ImageF& image, FrameResult* result) {
  // Candidates: keyframes nearest (camera centre) to the last written pose.
  std::vector<std::pair<double, int>> order;
  for (int i = 0; i < static_cast<int>(keyframes_.size()); ++i) {
    const double d = (keyframes_[i]->kf.S_w_kf.translation() - last_T_w_c_.translation()).norm();
    order.emplace_back(d, i);
  }
  std::sort(order.begin(), order.end());
  const int n = std::min<int>(order.size(), options_.relocalisation.max_candidates);
  tracker_.SetMaxFinalCost(CostLimit());
  const TrackingFrame frame = TrackingFrame::Build(
      image, options_.camera, options_.reference.num_levels, options_.tracking.finest_level);
  for (int c = 0; c < n; ++c) {
    const int i = order[c].second;
    KeyframeSlot& slot = *keyframes_[i];
    const Sim3 S_kf_f = slot.kf.S_w_kf.Inverse() * Sim3(last_T_w_c_);
    SE3 guess(S_kf_f.so3(), S_kf_f.translation());
    SE3 previous = guess;
    if (i == current_ && have_last_) {
      // The keyframe lost against: the motion model still knows where the camera was heading.
      guess = PredictPose(t_s);
      previous = last_T_kf_f_;
    }
    const RecoveryOutcome out = TrackWithRecovery(tracker_, Reference(slot), frame, guess, previous,
                                                  AffineBrightness{}, options_.recovery);
    if (out.result.lost) continue;
    current_ = i;
    have_last_ = false;
    have_prev_ = false;
    AcceptPose(t_s, out.result.T_kf_f);
    result->state = FrameState::kRelocalised;
    result->T_w_c = WorldPose(slot, out.result.T_kf_f);
    result->keyframe_id = slot.id;
    result->good_fraction = out.result.good_fraction;
    result->final_cost = out.result.final_cost;
    result->residual_to_contrast = out.result.residual_to_contrast;
    result->loss_reason.clear();
    last_T_w_c_ = result->T_w_c;
    RememberPose(t_s, result->T_w_c);
    ++stats_.relocalised;
    // The other candidates' references were built for this search only (they are kept while
    // the search goes on, frame after frame, but not once it has succeeded).
    for (int k = 0; k < n; ++k) {
      if (order[k].second != i) keyframes_[order[k].second]->reference.reset();
    }
    (void)index;
    return true;
  }
  return false;
}

FrameResult System::Feed(int64_t index, double t_s, const ImageF& image) {
  ++stats_.frames;
  FrameResult r;
  r.index = index;
  r.t_s = t_s;
  if (image.width() != options_.camera.width || image.height() != options_.camera.height ||
      !(t_s > last_fed_t_s_)) {
    ++stats_.rejected_frames;
    ++stats_.lost;
    r.state = FrameState::kLost;
    r.loss_reason = !(t_s > last_fed_t_s_) ? "timestamp not increasing" : "wrong image size";
    Notify(r);
    return r;
  }
  last_fed_t_s_ = t_s;

  if (TexturedFraction(image, options_.depth.stereo.min_gradient) <
      options_.min_textured_fraction) {
    ++stats_.lost;
    // Only a frame after a map exists makes the next one relocalise.
    if (!keyframes_.empty()) ++consecutive_lost_;
    r.state = FrameState::kLost;
    r.loss_reason = "no texture";
    Notify(r);
    return r;
  }

  if (keyframes_.empty()) {
    // With a known motion the first keyframe is rectified too: an unrectified first keyframe
    // against rectified frames bends the map the whole run grows from (fast preset, known motion:
    // ATE 0.32 m with 55 of 150 frames lost with it raw, 0.054 m and none lost rectified).
    const bool rectify_first = known_T_w_c_at_ &&
                               options_.rolling_shutter.mode != RollingShutterMode::kOff &&
                               !options_.timing.is_global_shutter();
    const ImageF first = rectify_first ? RectifyWithKnownMotion(image, t_s) : image;
    last_image_ = first;
    r = Initialise(index, t_s, first);
    keyframes_[current_]->rectified = rectify_first;
    last_T_w_c_ = r.T_w_c;
    Notify(r);
    return r;
  }

  KeyframeSlot& slot = *keyframes_[current_];
  const bool rectify = options_.rolling_shutter.mode != RollingShutterMode::kOff &&
                       !options_.timing.is_global_shutter() &&
                       (options_.rolling_shutter.rectify_during_bootstrap || known_T_w_c_at_ ||
                        frames_since_init_ >= options_.bootstrap_frames);

  // Lost before: relocalise first (against nearby keyframes).
  if (consecutive_lost_ > 0) {
    Stopwatch watch;
    const bool ok = TryRelocalise(index, t_s, image, &r);
    stats_.times.track_s += watch.ElapsedSeconds();
    if (!ok) {
      ++consecutive_lost_;
      ++stats_.lost;
      r.state = FrameState::kLost;
      r.loss_reason = "relocalisation failed";
      Notify(r);
      return r;
    }
    consecutive_lost_ = 0;
    ++stats_.tracked;
    last_image_ = image;
    Notify(r);
    return r;
  }

  const SE3 T_kf_pred = PredictPose(t_s);
  tracker_.SetMaxFinalCost(CostLimit());
  Stopwatch watch;
  ImageF processed = rectify ? Rectify(image, t_s, T_kf_pred) : image;
  stats_.times.rectify_s += watch.ElapsedSeconds();

  watch.Restart();
  const TrackingReference& reference = Reference(slot);
  // One pyramid and gradients per frame, shared by tracking and the depth update.
  Frame frame = Frame::Build(static_cast<int>(index), t_s, processed, options_.camera,
                             options_.reference.num_levels);
  TrackingFrame tframe = TrackingFrame::Build(frame, options_.tracking.finest_level);
  RecoveryOutcome outcome = TrackWithRecovery(tracker_, reference, tframe, T_kf_pred, last_T_kf_f_,
                                              affine_, options_.recovery);
  if (outcome.guess_index != 0) ++stats_.recovery_guesses;
  SE3TrackingResult tracking = outcome.result;
  stats_.times.track_s += watch.ElapsedSeconds();

  // Track → rectify with the tracked pose → track again (beyond the thesis' single pass).
  if (rectify && !tracking.lost) {
    for (int it = 0; it < options_.rolling_shutter.extra_iterations; ++it) {
      watch.Restart();
      processed = Rectify(image, t_s, tracking.T_kf_f);
      stats_.times.rectify_s += watch.ElapsedSeconds();
      watch.Restart();
      frame = Frame::Build(static_cast<int>(index), t_s, processed, options_.camera,
                           options_.reference.num_levels);
      tframe = TrackingFrame::Build(frame, options_.tracking.finest_level);
      SE3TrackingResult again = tracker_.Track(reference, tframe, tracking.T_kf_f, tracking.affine);
      stats_.times.track_s += watch.ElapsedSeconds();
      if (again.lost) break;
      tracking = again;
    }
  }

  ++frames_since_init_;
  // During the bootstrap the random initial depth is still converging: only divergence counts.
  const bool bootstrap = frames_since_init_ <= options_.bootstrap_frames;
  const bool lost = tracking.lost && (!bootstrap || tracking.loss == TrackingLoss::kDiverged);
  r.good_fraction = tracking.good_fraction;
  r.final_cost = tracking.final_cost;
  r.residual_to_contrast = tracking.residual_to_contrast;
  r.keyframe_id = slot.id;
  if (lost && bootstrap && keyframes_.size() == 1) {
    // The random initial depth has not converged and tracking diverged: start again from this
    // frame (a new random map at the last written pose) instead of staying lost for good.
    // Frames written so far keep their poses; the new map starts at the last written pose.
    for (FrameRecord& rec : frame_records_) {
      if (rec.keyframe >= 0) {
        rec.T = WorldPose(*keyframes_[rec.keyframe], rec.T);
        rec.keyframe = -1;
      }
    }
    keyframes_.clear();
    edges_.clear();
    stats_.keyframes = 0;
    ++stats_.reinitialisations;
    last_image_ = image;
    r = Initialise(index, t_s, image);
    last_T_w_c_ = r.T_w_c;
    Notify(r);
    return r;
  }
  if (lost) {
    ++stats_.lost;
    ++consecutive_lost_;
    r.state = FrameState::kLost;
    r.loss_reason = ToString(tracking.loss);
    Notify(r);
    return r;
  }

  const SE3 T_kf_f = tracking.T_kf_f;
  RememberCost(tracking.final_cost);
  if (options_.tracking.estimate_affine) affine_ = tracking.affine;
  AcceptPose(t_s, T_kf_f);
  r.state = FrameState::kTracked;
  r.T_w_c = WorldPose(slot, T_kf_f);
  last_T_w_c_ = r.T_w_c;
  last_image_ = processed;
  ++stats_.tracked;
  RememberPose(t_s, r.T_w_c);

  // Keyframe choice (weighted distance and usage) or a depth refinement.
  const SE3 T_f_kf = T_kf_f.Inverse();
  const float mean_idepth = depth::MeanIdepth(slot.kf.depth);
  const float usage = depth::PointUsage(slot.kf.depth, options_.camera, T_f_kf);
  // During the bootstrap a keyframe may replace the first one once its random depth has been
  // refined by a few frames: fast motion leaves the first keyframe's view before the bootstrap
  // ends (fast preset: 60° in 20 frames, usage 0.2), and a keyframe propagated from what is
  // left of it is too sparse to track.
  const bool may_change =
      !bootstrap || (slot.depth_updates >= options_.bootstrap_keyframe_updates &&
                     usage < options_.bootstrap_keyframe_max_usage);
  // The first rectified frame after the bootstrap replaces a keyframe whose image is raw:
  // rectified frames tracked against and refining a raw keyframe mix two image geometries
  // (slow preset, keyframe source: ATE 0.267 → 0.161 m; velocity 0.040 → 0.037 m).
  const bool raw_keyframe = rectify && !slot.rectified && !bootstrap &&
                            options_.rolling_shutter.new_keyframe_when_rectification_starts;
  if (raw_keyframe ||
      (may_change && depth::NeedNewKeyframe(T_f_kf, mean_idepth, usage, options_.keyframes))) {
    MakeKeyframe(processed, t_s, T_kf_f, tracking);
    keyframes_[current_]->rectified = rectify;
    r.new_keyframe = true;
    r.keyframe_id = keyframes_[current_]->id;
  } else {
    watch.Restart();
    const depth::UpdateStats us = depth::UpdateDepth(frame, T_f_kf, options_.depth, &slot.kf);
    if (us.skipped_no_baseline) {
      ++stats_.depth_skipped;
    } else {
      ++stats_.depth_updates;
      ++slot.depth_updates;
      slot.reference_dirty = true;
    }
    stats_.times.depth_s += watch.ElapsedSeconds();
  }
  Notify(r);
  return r;
}

void System::OptimiseGraph() {
  if (edges_.empty()) return;
  Stopwatch watch;
  std::map<int, Sim3> poses;
  for (const auto& slot : keyframes_) poses[slot->id] = slot->kf.S_w_kf;
  const optim::PoseGraphSummary summary =
      optim::OptimisePoseGraph(edges_, {keyframes_.front()->id}, options_.pose_graph, &poses);
  if (summary.usable) {
    for (auto& slot : keyframes_) slot->kf.S_w_kf = poses[slot->id];
  }
  ++stats_.graph_optimisations;
  finished_since_optimisation_ = 0;
  stats_.times.graph_s += watch.ElapsedSeconds();
}

Trajectory System::FrameTrajectory() const {
  Trajectory out;
  out.reserve(frame_records_.size());
  for (const FrameRecord& rec : frame_records_) {
    out.push_back(
        {rec.t_s, rec.keyframe >= 0 ? WorldPose(*keyframes_[rec.keyframe], rec.T) : rec.T});
  }
  return out;
}

void System::AddConstraint(KeyframeSlot& a, KeyframeSlot& b, const loop::KeyframeAlignmentData& db,
                           bool to_parent, bool* loop_closed) {
  const loop::ConstraintOptions& co = options_.loop.constraints;
  // Built on demand: keeping these for every keyframe would double the map's memory.
  const loop::KeyframeAlignmentData da =
      loop::BuildAlignmentData(a.kf, options_.camera, options_.reference, co.tracker.finest_level);
  const Sim3 guess = a.kf.S_w_kf.Inverse() * b.kf.S_w_kf;  // from the current graph
  // Far apart in the graph: its relative scale may have drifted beyond the alignment's basin.
  const bool far = std::abs(a.id - b.id) > options_.loop.min_loop_id_gap;
  const loop::Sim3Constraint c = loop::ComputeConstraint(a.id, da, b.id, db, guess, co, far);
  if (!c.accepted) {
    ++stats_.rejected_constraints;
    return;
  }
  ++stats_.sim3_constraints;
  if (to_parent && b.odometry_edge >= 0 && !options_.loop.keep_odometry_edge) {
    edges_[b.odometry_edge] = c.edge;  // replaces the odometry edge parent → b
  } else {
    edges_.push_back(c.edge);
    ++stats_.graph_edges;
  }
  if (far) {
    ++stats_.loop_constraints;
    *loop_closed = true;
  }
}

void System::FinishKeyframe(KeyframeSlot& slot) {
  if (!options_.loop.enabled || slot.finished) return;
  slot.finished = true;
  Stopwatch watch;
  bool loop_closed = false;
  const loop::KeyframeAlignmentData data = loop::BuildAlignmentData(
      slot.kf, options_.camera, options_.reference, options_.loop.constraints.tracker.finest_level);
  const int parent_index = slot.parent;  // ids are indices into keyframes_
  if (parent_index >= 0) AddConstraint(*keyframes_[parent_index], slot, data, true, &loop_closed);
  // Candidates among the other finished keyframes, by the graph's current poses.
  std::vector<loop::KeyframePose> poses;
  for (const auto& k : keyframes_) {
    if (k->finished && k->id != slot.id && k->id != slot.parent) {
      poses.push_back({k->id, k->kf.S_w_kf});
    }
  }
  const std::vector<int> candidates = loop::SelectCandidates(poses, {slot.id, slot.kf.S_w_kf},
                                                             options_.loop.constraints.candidates);
  for (const int id : candidates) AddConstraint(*keyframes_[id], slot, data, false, &loop_closed);
  stats_.times.constraints_s += watch.ElapsedSeconds();
  ++finished_since_optimisation_;
  if (loop_closed || finished_since_optimisation_ >= options_.loop.optimise_every_keyframes) {
    OptimiseGraph();
  }
}

void System::Finish() {
  // The last keyframe's depth is final too: its constraints (a return to the start is found
  // here at the latest), then the final solve.
  if (current_ >= 0) FinishKeyframe(*keyframes_[current_]);
  OptimiseGraph();
}

Trajectory System::KeyframeTrajectory() const {
  Trajectory out;
  for (const auto& slot : keyframes_) out.push_back({slot->t_s, slot->kf.S_w_kf.ToSE3()});
  return out;
}

std::vector<PlyPoint> System::PointCloud(float max_idepth_var, int min_validity) const {
  std::vector<PlyPoint> points;
  for (const auto& slot : keyframes_) {
    const DepthMap& d = slot->kf.depth;
    const ImageF& img = slot->kf.frame.image(0);
    for (int y = 0; y < d.height; ++y) {
      for (int x = 0; x < d.width; ++x) {
        const int i = d.index(x, y);
        if (!d.valid[i] || !(d.idepth[i] > 0) || d.idepth_var[i] > max_idepth_var ||
            d.validity[i] < min_validity) {
          continue;
        }
        const Vec3 p_kf = options_.camera.Unproject({double(x), double(y)}) / d.idepth[i];
        const Vec3 p_w = slot->kf.S_w_kf * p_kf;
        PlyPoint p;
        p.x = static_cast<float>(p_w.x());
        p.y = static_cast<float>(p_w.y());
        p.z = static_cast<float>(p_w.z());
        p.intensity = img(x, y);
        points.push_back(p);
      }
    }
  }
  return points;
}

}  // namespace rsslam::system
