#include "rsslam/system/mapping_stage.h"

#include <algorithm>
#include <atomic>
#include <utility>

#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/init.h"
#include "rsslam/depth/propagate.h"
#include "rsslam/util/timer.h"

namespace rsslam::system {

MappingStage::MappingStage(const SystemOptions& options, const depth::DepthOptions& depth,
                           KeyframeStore* store, SystemStats* stats, ExperimentHooks* hooks)
    : options_(options), depth_(depth), store_(store), stats_(stats), hooks_(hooks) {
  if (options.backend == Backend::kWindow) window_ = std::make_unique<WindowBackend>(options);
}

int MappingStage::StartMap(int64_t index, double t_s, const ImageF& image, const SE3& T_w_c,
                           std::optional<DepthMap> seeded) {
  if (window_) window_->Reset();
  auto slot = std::make_unique<KeyframeSlot>();
  slot->id = store_->size();
  slot->t_s = t_s;
  slot->kf.frame = Frame::Build(static_cast<int>(index), t_s, image, options_.camera,
                                options_.tracking.reference.num_levels, /*gradients=*/false);
  slot->kf.depth.Reset(image.width(), image.height());
  if (seeded) {
    slot->kf.depth = std::move(*seeded);
    hooks_->OnKeyframeDepth(slot->id, t_s, DepthEvent::kMade, &slot->kf.depth);
  } else {
    // LSD-SLAM's random initialisation: reproducible from the seed; the run-to-run variation of
    // the stability experiment (thesis eqs. 3.6–3.7) comes from here.
    depth::InitRandomDepth(options_.seed, options_.depth.init, options_.depth.stereo.min_gradient,
                           &slot->kf);
  }
  // The first keyframe defines the world frame (at the last written pose after a re-init).
  slot->kf.S_w_kf = Sim3(T_w_c);
  current_ = store_->Add(std::move(slot));
  ++stats_->keyframes;
  return current_;
}

MappingStage::Outcome MappingStage::Map(MappingJob& job) {
  KeyframeSlot& slot = *store_->Slot(current_);
  Outcome out;
  out.keyframe_id = slot.id;
  SE3 T_kf_f = job.T_kf_f;
  if (job.keyframe_id != slot.id) {
    // Threaded: tracked against the keyframe this one was made from, before tracking saw it.
    if (job.keyframe_id != slot.parent) {
      ++stats_->depth_dropped_stale;
      return out;
    }
    T_kf_f = slot.T_parent_kf.Inverse() * T_kf_f;
    T_kf_f.translation() /= slot.idepth_scale;
    // The velocity is in the frame's own coordinates: only its length unit changes.
    job.velocity.head<3>() /= slot.idepth_scale;
    job.affine = Compose(job.affine, Inverse(slot.brightness_parent));
  }
  if (job.new_keyframe) {
    out.graph = MakeKeyframe(job, T_kf_f);
    out.keyframe_id = current_;
    return out;
  }
  if (slot.retired) {
    // Tracked again after a relocalisation: its depth is final (its gradients were released, and
    // the graph stage may be reading it); the next keyframe made from it gets the new frames'.
    ++stats_->depth_dropped_stale;
    return out;
  }
  Refine(job, T_kf_f, &slot, &out);
  return out;
}

void MappingStage::Refine(MappingJob& job, const SE3& T_kf_f, KeyframeSlot* slot, Outcome* out) {
  Stopwatch watch;
  const depth::StereoBrightness brightness{static_cast<float>(job.affine.a),
                                           static_cast<float>(job.affine.b)};
  const depth::UpdateStats us =
      job.raw_rows ? depth::UpdateDepthRows(job.raw_image, {T_kf_f, job.velocity, options_.timing},
                                            depth_, &slot->kf, brightness)
                   : depth::UpdateDepth(job.frame, T_kf_f.Inverse(), depth_, &slot->kf, brightness);
  stats_->times.depth_s += watch.ElapsedSeconds();
  if (us.skipped_no_baseline) {
    ++stats_->depth_skipped;
    return;
  }
  ++stats_->depth_updates;
  ++slot->depth_updates;
  slot->reference_dirty = true;
  hooks_->OnKeyframeDepth(slot->id, slot->t_s, DepthEvent::kUpdated, &slot->kf.depth);
  out->depth_changed = true;
}

GraphJob MappingStage::MakeKeyframe(const MappingJob& tracked, const SE3& T_kf_f) {
  Stopwatch watch;
  KeyframeSlot& old = *store_->Slot(current_);
  const Sim3 S_w_old = store_->PoseOf(current_);
  auto slot = std::make_unique<KeyframeSlot>();
  slot->id = store_->size();  // only this stage adds keyframes
  slot->t_s = tracked.t_s;
  slot->kf.frame = Frame::Build(slot->id, tracked.t_s, tracked.image, options_.camera,
                                options_.tracking.reference.num_levels, /*gradients=*/false);
  const float s = depth::MakeKeyframeDepth(old.kf, T_kf_f.Inverse(), depth_, &slot->kf);
  hooks_->OnKeyframeDepth(old.id, old.t_s, DepthEvent::kReplaced, &old.kf.depth);
  hooks_->OnKeyframeDepth(slot->id, tracked.t_s, DepthEvent::kMade, &slot->kf.depth);
  slot->kf.S_w_kf = depth::ApplyIdepthScale(S_w_old * Sim3(T_kf_f), s);
  slot->parent = old.id;
  slot->T_parent_kf = T_kf_f;
  slot->idepth_scale = s;
  slot->rectified = tracked.rectified;
  slot->brightness_parent = tracked.affine;
  slot->brightness_first = Compose(tracked.affine, old.brightness_first);

  // Odometry edge old → new for the pose graph, weighted by the tracking Hessian (translation and
  // rotation) and a scale weight of the same order as the translation's.
  GraphJob job;
  optim::PoseGraphEdge& edge = job.odometry;
  edge.from = old.id;
  edge.to = slot->id;
  edge.S_from_to = S_w_old.Inverse() * slot->kf.S_w_kf;
  Mat7 info = Mat7::Identity();
  const Mat6 H = tracked.tracking.hessian;
  if (H.allFinite() && H.trace() > 0) {
    info.block<6, 6>(0, 0) = H / std::max(1.0, H.trace() / 6.0) * 1e4 + 1e-6 * Mat6::Identity();
    info(6, 6) = info.block<3, 3>(0, 0).trace() / 3.0;
  }
  edge.information = info;
  job.new_id = slot->id;
  job.finished_id = old.id;

  // The old keyframe is no longer refined: its gradients go (once: a keyframe tracked again after
  // a relocalisation may be read by the graph stage meanwhile), and its tracking reference (only
  // the current keyframe is tracked against; relocalisation rebuilds one on demand).
  if (!old.retired) old.kf.frame.ReleaseGradients();
  old.retired = true;
  if (!old.reference_dirty) job.finished_reference = old.reference;
  old.reference.reset();
  stats_->times.keyframe_s += watch.ElapsedSeconds();
  if (window_) {
    // Before the keyframe is in the store: the window corrects its depth.
    Stopwatch window_watch;
    RawKeyframeFrame raw;
    if (tracked.raw_rows) raw = {&tracked.raw_image, tracked.velocity};
    job.window_edges = window_->OnKeyframe(old, S_w_old, *slot, job.odometry.S_from_to, raw);
    stats_->times.window_s += window_watch.ElapsedSeconds();
    stats_->window_solves = window_->solves();
    stats_->window_rejected = window_->rejected();
    stats_->window_depth_corrections = window_->depth_corrections();
  }
  current_ = store_->Add(std::move(slot));
  ++stats_->keyframes;
  return job;
}

std::shared_ptr<const KeyframeView> MappingStage::View(bool snapshot) {
  Stopwatch watch;
  KeyframeSlot& slot = *store_->Slot(current_);
  auto view = std::make_shared<KeyframeView>();
  view->id = slot.id;
  view->t_s = slot.t_s;
  view->mean_idepth = depth::MeanIdepth(slot.kf.depth);
  view->images = &slot.kf.frame.pyramid;
  if (snapshot) {
    // The arrays the tracking reference and the keyframe decision read, copied into a buffer no
    // earlier view holds any more (no allocation in the steady state).
    std::shared_ptr<DepthMap> depth = SnapshotBuffer();
    const DepthMap& d = slot.kf.depth;
    depth->width = d.width;
    depth->height = d.height;
    depth->idepth = d.idepth;
    depth->idepth_var = d.idepth_var;
    depth->idepth_smoothed = d.idepth_smoothed;
    depth->valid = d.valid;
    view->depth = std::move(depth);
    stats_->times.snapshot_s += watch.ElapsedSeconds();
  } else {
    // The slot outlives the view's use within the frame (no ownership).
    slot.Reference(options_.camera, options_.tracking.reference);
    view->reference = slot.reference;
    view->depth =
        std::shared_ptr<const DepthMap>(std::shared_ptr<const DepthMap>(), &slot.kf.depth);
    stats_->times.view_s += watch.ElapsedSeconds();
  }
  view->parent = slot.parent;
  view->T_parent_kf = slot.T_parent_kf;
  view->idepth_scale = slot.idepth_scale;
  view->depth_updates = slot.depth_updates;
  view->rectified = slot.rectified;
  view->brightness_parent = slot.brightness_parent;
  return view;
}

std::shared_ptr<DepthMap> MappingStage::SnapshotBuffer() {
  for (const std::shared_ptr<DepthMap>& buffer : snapshot_buffers_) {
    if (buffer.use_count() == 1) {
      // Only this list holds it: every view that held it was released (and its reads happened
      // before the release's decrement, which this fence orders before the reuse).
      std::atomic_thread_fence(std::memory_order_acquire);
      return buffer;
    }
  }
  auto buffer = std::make_shared<DepthMap>();
  // Views alive at once: the published one, the tracked one and one being released; more only
  // while the tracking thread holds on to old ones (those are then not recycled).
  if (snapshot_buffers_.size() < 4) snapshot_buffers_.push_back(buffer);
  return buffer;
}

}  // namespace rsslam::system
