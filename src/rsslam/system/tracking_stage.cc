#include "rsslam/system/tracking_stage.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "rsslam/depth/keyframe_selection.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_recovery.h"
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

FrameResult LostResult(FrameResult r, const char* reason) {
  r.state = FrameState::kLost;
  r.loss_reason = reason;
  return r;
}

}  // namespace

TrackingStage::TrackingStage(const SystemOptions& options, const KeyframeStore* store,
                             SystemStats* stats, ExperimentHooks* hooks)
    : options_(options),
      store_(store),
      stats_(stats),
      hooks_(hooks),
      global_shutter_(MakeGlobalShutterStrategy(options)),
      strategy_(MakeShutterStrategy(options, hooks)),
      tracker_(options.tracking.tracker),
      keyframes_(options.KeyframeSelection()) {}

TrackingStage::Need TrackingStage::Admit(int64_t index, double t_s, const ImageF& image,
                                         FrameResult* r) {
  ++stats_->frames;
  r->index = index;
  r->t_s = t_s;
  if (image.width() != options_.camera.width || image.height() != options_.camera.height ||
      !(t_s > last_fed_t_s_)) {
    ++stats_->rejected_frames;
    ++stats_->lost;
    *r = LostResult(*r, !(t_s > last_fed_t_s_) ? "timestamp not increasing" : "wrong image size");
    return Need::kDone;
  }
  last_fed_t_s_ = t_s;
  const bool have_map = view_ != nullptr || store_->size() > 0;
  if (TexturedFraction(image, options_.depth.stereo.min_gradient) <
      options_.tracking.min_textured_fraction) {
    // Direct tracking has nothing to align: no pose, and no map is started from it.
    ++stats_->lost;
    if (have_map) ++consecutive_lost_;  // the next frame relocalises
    *r = LostResult(*r, "no texture");
    return Need::kDone;
  }
  if (!have_map) return Need::kMap;
  return consecutive_lost_ > 0 ? Need::kRelocalisation : Need::kTracking;
}

FrameResult TrackingStage::Started(int64_t index, double t_s, const ImageF& image,
                                   int keyframe_id, bool seeded) {
  motion_.Restart(t_s, last_T_w_c_);
  frames_since_init_ = seeded ? options_.bootstrap.frames + 1 : 0;  // seeded: as after it
  recent_costs_.clear();
  affine_ = AffineBrightness{};
  last_image_ = image;
  FrameResult r;
  r.index = index;
  r.t_s = t_s;
  r.state = FrameState::kInitialised;
  r.T_w_c = last_T_w_c_;  // where the new map's first keyframe is (S_w_kf)
  r.keyframe_id = keyframe_id;
  r.new_keyframe = true;
  r.good_fraction = 1.0;
  ++stats_->tracked;
  return r;
}

void TrackingStage::DetachFrameRecords() {
  for (FrameRecord& rec : frame_records_) {
    if (rec.keyframe >= 0) {
      rec.T = store_->WorldPose(rec.keyframe, rec.T);
      rec.keyframe = -1;
    }
  }
}

void TrackingStage::SetView(std::shared_ptr<const KeyframeView> next) {
  if (next == nullptr || next == view_) return;
  if (!view_ || next->id != view_->id) first_final_cost_.reset();
  if (view_ && next->id != view_->id) {
    if (requested_from_ == view_->id && next->parent == view_->id) {
      // The keyframe asked for was made: the motion model moves into its frame and units, and
      // the brightness guess with it (against the new keyframe, the frame it was made from has
      // identity).
      motion_.MoveInto(next->T_parent_kf, next->idepth_scale, next->t_s);
      affine_ = Compose(affine_, Inverse(next->brightness_parent));
    }
    requested_from_ = -1;
  }
  view_ = std::move(next);
}

void TrackingStage::ResetView() {
  view_.reset();
  first_final_cost_.reset();
  requested_from_ = -1;
}

FrameInput TrackingStage::Input(int64_t index, double t_s, const ImageF& image) const {
  FrameInput in;
  in.index = index;
  in.t_s = t_s;
  in.raw = &image;
  in.view = view_.get();
  in.S_w_kf = store_->PoseOf(view_->id);
  in.T_kf_pred = motion_.Predict(t_s);
  in.cost_limit = CostLimit();
  in.affine = affine_;
  in.motion = &motion_;
  return in;
}

bool TrackingStage::Track(int64_t index, double t_s, const ImageF& image, FrameResult* r,
                          MappingJob* job) {
  // The rolling shutter is handled once the random initial depth has converged: the motion
  // predicted from poses tracked against it bends images more than the shutter does.
  const bool rs_active = frames_since_init_ >= options_.bootstrap.frames;
  ShutterStrategy& strategy = rs_active ? *strategy_ : *global_shutter_;
  TrackedFrame tracked = strategy.Track(Input(index, t_s, image));
  stats_->times.rectify_s += tracked.rectify_s;
  stats_->times.track_s += tracked.track_s;
  stats_->recovery_guesses += tracked.needed_recovery;
  const SE3TrackingResult& tracking = tracked.tracking;

  ++frames_since_init_;
  // During the bootstrap the random initial depth is still converging: only divergence counts.
  const bool bootstrap = frames_since_init_ <= options_.bootstrap.frames;
  const bool lost = tracking.lost && (!bootstrap || tracking.loss == TrackingLoss::kDiverged);
  r->good_fraction = tracking.good_fraction;
  r->final_cost = tracking.final_cost;
  r->residual_to_contrast = tracking.residual_to_contrast;
  r->velocity = tracked.velocity;
  r->keyframe_id = view_->id;
  if (lost && bootstrap && store_->size() == 1) return false;
  if (lost) {
    ++stats_->lost;
    ++consecutive_lost_;
    *r = LostResult(*r, ToString(tracking.loss));
    return true;
  }
  RememberCost(tracking.final_cost);
  if (options_.tracking.tracker.estimate_affine) affine_ = tracking.affine;
  motion_.Accept(t_s, tracking.T_kf_f);
  r->state = FrameState::kTracked;
  r->T_w_c = store_->WorldPose(view_->id, tracking.T_kf_f);
  last_T_w_c_ = r->T_w_c;
  last_image_ = tracked.processed;
  ++stats_->tracked;
  motion_.Remember(t_s, r->T_w_c);
  Decide(index, t_s, image, bootstrap, rs_active && strategy_->rectifies(), std::move(tracked), r,
         job);
  return true;
}

void TrackingStage::Decide(int64_t index, double t_s, const ImageF& image, bool bootstrap,
                           bool rectifying, TrackedFrame tracked, FrameResult* r,
                           MappingJob* job) {
  const KeyframeView& view = *view_;
  const SE3& T_kf_f = tracked.tracking.T_kf_f;
  const float usage = depth::PointUsage(*view.depth, options_.camera, T_kf_f.Inverse());
  // During the bootstrap the first keyframe may be replaced once its random depth was refined a
  // few times and the camera is leaving its view (a keyframe propagated from what is left of it
  // later is too sparse to track).
  const BootstrapOptions& bo = options_.bootstrap;
  const bool may_change =
      !bootstrap || (view.depth_updates >= bo.keyframe_updates && usage < bo.keyframe_max_usage);
  // The first rectified frame replaces a raw keyframe: rectified frames tracked against and
  // refining a raw keyframe would mix two image geometries.
  const bool raw_keyframe = rectifying && !view.rectified && !bootstrap;
  // The keyframe is left when the camera moved away from it (closeness) or when it no longer
  // explains the image as it did for the first frame tracked on it (the residual rule).
  const double cost = tracked.tracking.final_cost;
  if (!first_final_cost_) first_final_cost_ = cost;
  const bool moved_on =
      depth::NeedNewKeyframe(T_kf_f.Inverse(), view.mean_idepth, usage, keyframes_) ||
      depth::TrackingCostRose(cost, *first_final_cost_, keyframes_);
  job->valid = true;
  job->new_keyframe = requested_from_ < 0 && (raw_keyframe || (may_change && moved_on));
  job->index = index;
  job->t_s = t_s;
  job->keyframe_id = view.id;
  job->T_kf_f = T_kf_f;
  job->affine = tracked.tracking.affine;
  job->frame = std::move(tracked.frame);
  job->raw_rows = tracked.raw_rows;
  if (tracked.raw_rows) job->raw_image = image;
  job->velocity = tracked.velocity;
  job->droppable = !bootstrap && !job->new_keyframe;
  job->rectified = rectifying;
  if (job->new_keyframe) {
    job->tracking = tracked.tracking;
    job->image = std::move(tracked.processed);
    hooks_->OnKeyframeImage(t_s, image, &job->image);
    requested_from_ = view.id;
    r->new_keyframe = true;
  }
}

std::optional<TrackingStage::Relocalisation> TrackingStage::Relocalise(double t_s,
                                                                       const ImageF& image,
                                                                       FrameResult* r) {
  Stopwatch watch;
  // The other stages are idle: the slots may be read and their references built here.
  tracker_.SetMaxFinalCost(CostLimit());
  const TrackingFrame frame =
      TrackingFrame::Build(image, options_.camera, options_.tracking.reference.num_levels,
                           options_.tracking.tracker.schedule.finest_level);
  const std::vector<int> nearest = NearestKeyframes();
  std::optional<Relocalisation> found;
  for (size_t c = 0; c < nearest.size() && !found; ++c) {
    found = TryRelocalise(nearest[c], frame, t_s, /*from_last_pose=*/true);
  }
  // The nearest ones' references are kept for the next lost frame, unless one was found.
  for (size_t c = 0; found && c < nearest.size(); ++c) {
    if (nearest[c] != found->keyframe_id) store_->Slot(nearest[c])->reference.reset();
  }
  // Then a few more of the map, at their own poses (LSD-SLAM's relocaliser): the camera may
  // have moved far while lost, or come back to where it started. A sweep over the lost frames
  // reaches every keyframe; the references it builds are dropped again, so memory stays bounded.
  for (const int id : found ? std::vector<int>() : SweepKeyframes(nearest)) {
    if (!found) {
      found = TryRelocalise(id, frame, t_s, /*from_last_pose=*/false);
      if (found && !ConfirmedByNeighbour(*found, frame)) found.reset();
    }
    if (!found || found->keyframe_id != id) store_->Slot(id)->reference.reset();
  }
  stats_->times.track_s += watch.ElapsedSeconds();
  if (!found) {
    ++consecutive_lost_;
    ++stats_->lost;
    *r = LostResult(*r, "relocalisation failed");
  }
  return found;
}

bool TrackingStage::ConfirmedByNeighbour(const Relocalisation& hit, const TrackingFrame& frame) {
  const int neighbour = store_->Locked([&](const auto& slots) {
    const int parent = slots[hit.keyframe_id]->parent;
    if (parent >= 0) return parent;
    for (const auto& slot : slots) {
      if (slot->parent == hit.keyframe_id) return slot->id;
    }
    return -1;
  });
  if (neighbour < 0) return false;
  KeyframeSlot& slot = *store_->Slot(neighbour);
  // The hit's pose in the neighbour (its units), where the frame must track to.
  const Sim3 S_n_f = slot.kf.S_w_kf.Inverse() * store_->PoseOf(hit.keyframe_id) *
                     Sim3(hit.tracking.T_kf_f);
  const SE3 predicted(S_n_f.so3(), S_n_f.translation());
  const SE3TrackingResult check = tracker_.Track(
      slot.Reference(options_.camera, options_.tracking.reference), frame, predicted,
      BrightnessGuess(slot));
  slot.reference.reset();  // built for this check only (the hit's own is kept)
  if (check.lost) return false;
  // Keyframe units have a mean inverse depth near 1: 5 % of the scene's depth and 2 degrees.
  const SE3 moved = predicted.Inverse() * check.T_kf_f;
  return moved.translation().norm() < 0.05 && moved.so3().Log().norm() < 2.0 * M_PI / 180.0;
}

std::vector<int> TrackingStage::NearestKeyframes() const {
  std::vector<std::pair<double, int>> order = store_->Locked([&](const auto& slots) {
    std::vector<std::pair<double, int>> o;
    for (const auto& slot : slots) {
      o.emplace_back((slot->kf.S_w_kf.translation() - last_T_w_c_.translation()).norm(), slot->id);
    }
    return o;
  });
  std::sort(order.begin(), order.end());
  order.resize(std::min<size_t>(order.size(), options_.tracking.relocalisation_candidates));
  std::vector<int> ids;
  for (const auto& [distance, id] : order) ids.push_back(id);
  return ids;
}

std::vector<int> TrackingStage::SweepKeyframes(const std::vector<int>& nearest) {
  const int size = store_->size();
  std::vector<int> ids;
  for (int k = 0; k < size && static_cast<int>(ids.size()) <
                                  options_.tracking.relocalisation_candidates; ++k) {
    const int id = (sweep_next_ + k) % size;
    if (std::find(nearest.begin(), nearest.end(), id) == nearest.end()) ids.push_back(id);
  }
  if (!ids.empty()) sweep_next_ = (ids.back() + 1) % size;
  return ids;
}

std::optional<TrackingStage::Relocalisation> TrackingStage::TryRelocalise(
    int id, const TrackingFrame& frame, double t_s, bool from_last_pose) {
  KeyframeSlot& slot = *store_->Slot(id);
  SE3 guess, previous;  // at the keyframe's own pose
  if (from_last_pose) {
    const Sim3 S_kf_f = slot.kf.S_w_kf.Inverse() * Sim3(last_T_w_c_);
    previous = guess = SE3(S_kf_f.so3(), S_kf_f.translation());
    if (view_ && slot.id == view_->id && motion_.have_last()) {
      // The keyframe lost against: the motion model still knows where the camera was heading.
      guess = motion_.Predict(t_s);
      previous = motion_.last_T_kf_f();
    }
  }
  const RecoveryOutcome out = TrackWithRecovery(
      tracker_, slot.Reference(options_.camera, options_.tracking.reference), frame, guess,
      previous, BrightnessGuess(slot), options_.tracking.recovery);
  if (out.result.lost) return std::nullopt;
  return Relocalisation{slot.id, out.result};
}

void TrackingStage::Relocalised(double t_s, const ImageF& image, const Relocalisation& found,
                                FrameResult* r) {
  if (options_.tracking.tracker.estimate_affine) affine_ = found.tracking.affine;
  motion_.Forget();
  motion_.Accept(t_s, found.tracking.T_kf_f);
  r->state = FrameState::kRelocalised;
  r->T_w_c = store_->WorldPose(found.keyframe_id, found.tracking.T_kf_f);
  r->keyframe_id = found.keyframe_id;
  r->good_fraction = found.tracking.good_fraction;
  r->final_cost = found.tracking.final_cost;
  r->residual_to_contrast = found.tracking.residual_to_contrast;
  r->loss_reason.clear();
  last_T_w_c_ = r->T_w_c;
  motion_.Remember(t_s, r->T_w_c);
  ++stats_->relocalised;
  consecutive_lost_ = 0;
  ++stats_->tracked;
  last_image_ = image;
}

AffineBrightness TrackingStage::BrightnessGuess(const KeyframeSlot& slot) const {
  if (!options_.tracking.tracker.estimate_affine || !view_) return AffineBrightness{};
  // The last tracked frame against its keyframe, that against the first, the first against
  // `slot`: the exposure may have drifted far from the candidate's since it was made.
  const KeyframeSlot& from = *store_->Slot(view_->id);
  return Compose(Compose(affine_, from.brightness_first), Inverse(slot.brightness_first));
}

double TrackingStage::CostLimit() const {
  double limit = options_.tracking.tracker.loss.max_final_cost;
  if (recent_costs_.empty()) return limit;
  std::vector<double> sorted(recent_costs_.begin(), recent_costs_.end());
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  return std::max(limit, options_.tracking.max_cost_over_median * sorted[sorted.size() / 2]);
}

void TrackingStage::RememberCost(double final_cost) {
  if (!std::isfinite(final_cost)) return;
  recent_costs_.push_back(final_cost);
  while (static_cast<int>(recent_costs_.size()) > options_.tracking.cost_history_frames) {
    recent_costs_.pop_front();
  }
}

void TrackingStage::Record(const FrameResult& r) {
  if (!r.tracked()) return;
  FrameRecord rec;
  rec.t_s = r.t_s;
  rec.T = r.T_w_c;
  if (r.keyframe_id >= 0 && r.keyframe_id < store_->size()) {
    // T_kf_f = S_w_kf⁻¹ T_w_c, in the keyframe's units (its scale applied to the translation).
    const Sim3 S_kf_f = store_->PoseOf(r.keyframe_id).Inverse() * Sim3(r.T_w_c);
    rec.keyframe = r.keyframe_id;
    rec.T = SE3(S_kf_f.so3(), S_kf_f.translation());
  }
  frame_records_.push_back(rec);
}

Trajectory TrackingStage::FrameTrajectory() const {
  Trajectory out;
  out.reserve(frame_records_.size());
  for (const FrameRecord& rec : frame_records_) {
    out.push_back({rec.t_s, rec.keyframe >= 0 ? store_->WorldPose(rec.keyframe, rec.T) : rec.T});
  }
  return out;
}

}  // namespace rsslam::system
