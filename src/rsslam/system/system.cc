#include "rsslam/system/system.h"

#include <algorithm>
#include <cmath>

#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/init.h"
#include "rsslam/depth/keyframe_selection.h"
#include "rsslam/depth/propagate.h"
#include "rsslam/rs/motion.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_recovery.h"
#include "rsslam/util/error.h"
#include "rsslam/util/timer.h"

namespace rsslam::system {

struct System::KeyframeSlot {
  int id = 0;
  double t_s = 0;
  Keyframe kf;
  std::unique_ptr<TrackingReference> reference;  // rebuilt lazily after depth changes
  bool reference_dirty = true;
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
  for (Observer* o : observers_) o->OnFrame(r);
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

ImageF System::Rectify(const ImageF& raw, double t_s, const SE3& T_kf_f) const {
  const KeyframeSlot& slot = *keyframes_[current_];
  const RollingShutterOptions& rso = options_.rolling_shutter;
  rs::RectifierOptions ro = rso.rectifier;
  // During the bootstrap the map is the random initial depth: the tracked translation has neither
  // a meaningful direction nor scale (measured on the simulator: cosine to the true velocity
  // ≈ 0), while the rotation is already roughly right. Rectify with the rotation only until then.
  const bool bootstrap = frames_since_init_ < options_.bootstrap_frames;
  ro.model = (rso.mode == RollingShutterMode::kRectifyRotation || (bootstrap && !known_T_w_c_at_))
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
  const double t_end = t_s + options_.timing.readout_s;  // the last exposed row
  rs::IntraFrameMotion motion = predicted;
  if (known_T_w_c_at_) {
    motion = rs::IntraFrameMotion(t_s, known_T_w_c_at_(t_s), t_end, known_T_w_c_at_(t_end));
  }
  // The translation model's plane at the keyframe's mean depth (1 after normalisation).
  const float mean_idepth = depth::MeanIdepth(slot.kf.depth);
  ro.plane_depth =
      known_T_w_c_at_ ? known_plane_depth_ : ro.plane_depth / std::max(1e-3f, mean_idepth);
  const rs::RowWarp warp(options_.camera, options_.timing, motion, t_s, ro);
  ImageF out;
  rs::RectifyImage(raw, warp, &out);
  return out;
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
  slot->kf.frame = Frame::Build(slot->id, t_s, image, options_.camera,
                                options_.reference.num_levels);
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
  edges_.push_back(edge);
  ++stats_.graph_edges;

  // Release the old keyframe's gradients: it is no longer refined (memory stays bounded by the
  // keyframe images and depth maps).
  keyframes_[current_]->kf.frame.ReleaseGradients();
  keyframes_.push_back(std::move(slot));
  current_ = static_cast<int>(keyframes_.size()) - 1;
  ++stats_.keyframes;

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
  const TrackingFrame frame = TrackingFrame::Build(image, options_.camera,
                                                   options_.reference.num_levels,
                                                   options_.tracking.finest_level);
  for (int c = 0; c < n; ++c) {
    const int i = order[c].second;
    KeyframeSlot& slot = *keyframes_[i];
    const Sim3 S_kf_f = slot.kf.S_w_kf.Inverse() * Sim3(last_T_w_c_);
    const SE3 guess(S_kf_f.so3(), S_kf_f.translation());
    const RecoveryOutcome out = TrackWithRecovery(tracker_, Reference(slot), frame, guess, guess,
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
    result->loss_reason.clear();
    last_T_w_c_ = result->T_w_c;
    RememberPose(t_s, result->T_w_c);
    ++stats_.relocalised;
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

  if (keyframes_.empty()) {
    last_image_ = image;
    r = Initialise(index, t_s, image);
    last_T_w_c_ = r.T_w_c;
    Notify(r);
    return r;
  }

  KeyframeSlot& slot = *keyframes_[current_];
  const bool rectify = options_.rolling_shutter.mode != RollingShutterMode::kOff &&
                       !options_.timing.is_global_shutter();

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
  Stopwatch watch;
  ImageF processed = rectify ? Rectify(image, t_s, T_kf_pred) : image;
  stats_.times.rectify_s += watch.ElapsedSeconds();

  watch.Restart();
  const TrackingReference& reference = Reference(slot);
  TrackingFrame tframe = TrackingFrame::Build(processed, options_.camera,
                                              options_.reference.num_levels,
                                              options_.tracking.finest_level);
  RecoveryOutcome outcome = TrackWithRecovery(tracker_, reference, tframe, T_kf_pred,
                                              last_T_kf_f_, affine_, options_.recovery);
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
      tframe = TrackingFrame::Build(processed, options_.camera, options_.reference.num_levels,
                                    options_.tracking.finest_level);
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
  r.keyframe_id = slot.id;
  if (lost && bootstrap && keyframes_.size() == 1) {
    // The random initial depth has not converged and tracking diverged: start again from this
    // frame (a new random map at the last written pose) instead of staying lost for good.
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
  if (!bootstrap && depth::NeedNewKeyframe(T_f_kf, mean_idepth, usage, options_.keyframes)) {
    MakeKeyframe(processed, t_s, T_kf_f, tracking);
    r.new_keyframe = true;
    r.keyframe_id = keyframes_[current_]->id;
  } else {
    watch.Restart();
    const Frame frame = Frame::Build(static_cast<int>(index), t_s, processed, options_.camera,
                                     options_.reference.num_levels);
    const depth::UpdateStats us = depth::UpdateDepth(frame, T_f_kf, options_.depth, &slot.kf);
    if (us.skipped_no_baseline) {
      ++stats_.depth_skipped;
    } else {
      ++stats_.depth_updates;
      slot.reference_dirty = true;
    }
    stats_.times.depth_s += watch.ElapsedSeconds();
  }
  Notify(r);
  return r;
}

void System::Finish() {
  if (edges_.empty()) return;
  Stopwatch watch;
  std::map<int, Sim3> poses;
  for (const auto& slot : keyframes_) poses[slot->id] = slot->kf.S_w_kf;
  const optim::PoseGraphSummary summary =
      optim::OptimisePoseGraph(edges_, {keyframes_.front()->id}, options_.pose_graph, &poses);
  if (summary.usable) {
    for (auto& slot : keyframes_) slot->kf.S_w_kf = poses[slot->id];
  }
  stats_.times.graph_s += watch.ElapsedSeconds();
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
