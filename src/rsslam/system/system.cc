#include "rsslam/system/system.h"

#include <algorithm>

#include "rsslam/depth/propagate.h"
#include "rsslam/system/graph_stage.h"
#include "rsslam/system/mapping_stage.h"
#include "rsslam/system/runner.h"
#include "rsslam/system/tracking_stage.h"
#include "rsslam/util/error.h"

namespace rsslam::system {

System::System(const SystemOptions& options, ExperimentHooks* hooks)
    : options_(options), store_(options.keyframe_cache_dir) {
  options_.Check();
  mapping_depth_ = options_.depth;
  if (options_.runner.mode == RunnerMode::kThreaded) {
    RSSLAM_CHECK_MSG(hooks == nullptr, "the experiment hooks need the synchronous runner");
    mapping_depth_.num_threads = options_.runner.mapping_depth_threads;
  }
  ExperimentHooks* h = hooks != nullptr ? hooks : &no_hooks_;
  tracking_ = std::make_unique<TrackingStage>(options_, &store_, &stats_, h);
  mapping_ = std::make_unique<MappingStage>(options_, mapping_depth_, &store_, &stats_, h);
  graph_ = std::make_unique<GraphStage>(options_, &store_, &stats_);
  runner_ = MakeRunner(options_, &store_, mapping_.get(), graph_.get(), &stats_,
                       [this](int id, double t_s) { KeyframeMade(id, t_s); });
}

System::~System() = default;

void System::AddObserver(Observer* observer) {
  RSSLAM_CHECK(observer != nullptr);
  observers_.push_back(observer);
}

FrameResult System::Feed(int64_t index, double t_s, const ImageF& image) {
  RSSLAM_CHECK(!finished_);
  FrameResult r;
  MappingJob job;
  switch (tracking_->Admit(index, t_s, image, &r)) {
    case TrackingStage::Need::kDone:
      break;
    case TrackingStage::Need::kMap:
      r = StartMap(index, t_s, image);
      break;
    case TrackingStage::Need::kRelocalisation:
      Relocalise(t_s, image, &r);
      break;
    case TrackingStage::Need::kTracking:
      SyncView();
      if (!tracking_->Track(index, t_s, image, &r, &job)) r = Restart(index, t_s, image);
      break;
  }
  if (job.valid) runner_->Dispatch(std::move(job), tracking_->view()->id, &r);
  Notify(r);
  return r;
}

FrameResult System::StartMap(int64_t index, double t_s, const ImageF& image) {
  std::optional<DepthMap> seed;
  if (initial_depth_ && store_.size() == 0) {
    seed = std::move(initial_depth_);
    initial_depth_.reset();
  }
  const bool seeded = seed.has_value();
  const int id = mapping_->StartMap(index, t_s, image, tracking_->last_T_w_c(), std::move(seed));
  graph_->StartMap(id);
  tracking_->ResetView();
  if (options_.runner.mode == RunnerMode::kThreaded) {
    runner_->PublishCurrent();  // the other threads are idle
    SyncView();
  }
  const FrameResult r = tracking_->Started(index, t_s, image, id, seeded);
  KeyframeMade(id, t_s);
  return r;
}

FrameResult System::Restart(int64_t index, double t_s, const ImageF& image) {
  // The random initial depth did not converge and tracking diverged: a new random map at the
  // last written pose, instead of staying lost for good. Frames written keep their poses.
  runner_->WaitIdle();
  tracking_->DetachFrameRecords();
  store_.Clear();
  graph_->Reset();
  stats_.keyframes = 0;
  ++stats_.reinitialisations;
  return StartMap(index, t_s, image);
}

void System::Relocalise(double t_s, const ImageF& image, FrameResult* r) {
  runner_->WaitIdle();
  SyncView();
  const std::optional<TrackingStage::Relocalisation> found = tracking_->Relocalise(t_s, image, r);
  if (!found) return;
  store_.Slot(found->keyframe_id)->Expand();  // mapping refines and propagates the current one
  mapping_->SetCurrent(found->keyframe_id);
  runner_->PublishCurrent();
  tracking_->ResetView();
  SyncView();
  tracking_->Relocalised(t_s, image, *found, r);
}

void System::SyncView() { tracking_->SetView(runner_->LatestView(tracking_->view())); }

void System::KeyframeMade(int id, double t_s) {
  const Sim3 S_w_kf = store_.PoseOf(id);
  for (Observer* o : observers_) o->OnKeyframe(id, t_s, S_w_kf);
}

void System::Notify(const FrameResult& r) {
  tracking_->Record(r);
  for (Observer* o : observers_) o->OnFrame(r);
}

void System::Finish() {
  RSSLAM_CHECK(!finished_);
  finished_ = true;
  runner_->Finish();
  const int last = store_.size() > 0 ? mapping_->current() : -1;
  std::shared_ptr<const TrackingReference> reference;
  if (last >= 0) {
    const KeyframeSlot& slot = *store_.Slot(last);
    if (!slot.reference_dirty) reference = slot.reference;
  }
  graph_->Finish(last, std::move(reference));
}

Trajectory System::KeyframeTrajectory() const {
  return store_.Locked([](const auto& slots) {
    Trajectory out;
    for (const auto& slot : slots) out.push_back({slot->t_s, slot->kf.S_w_kf.ToSE3()});
    return out;
  });
}

Trajectory System::FrameTrajectory() const { return tracking_->FrameTrajectory(); }

const ImageF& System::last_processed_image() const { return tracking_->last_image(); }

std::vector<MapPoint> System::MapPoints(float max_idepth_var, int min_validity) const {
  std::vector<MapPoint> points;
  VisitMapPoints([&](const MapPoint& m) { points.push_back(m); },
                 {max_idepth_var, min_validity, 1});
  return points;
}

void System::VisitMapPoints(const std::function<void(const MapPoint&)>& f,
                            const MapPointFilter& filter) const {
  const int step = std::max(1, filter.pixel_step);
  store_.Locked([&](const auto& slots) {
    for (const auto& slot : slots) {
      const Vec3 c_w = slot->kf.S_w_kf.translation();
      slot->VisitEstimates(step, [&](int x, int y, float idepth, float idepth_var, int validity,
                                     float intensity) {
        if (!(idepth > 0) || idepth_var > filter.max_idepth_var || validity < filter.min_validity)
          return;
        const Vec3 p_kf = options_.camera.Unproject({double(x), double(y)}) / idepth;
        const Vec3 p_w = slot->kf.S_w_kf * p_kf;
        f({static_cast<float>(p_w.x()), static_cast<float>(p_w.y()), static_cast<float>(p_w.z()),
           intensity, slot->id, static_cast<float>((p_w - c_w).norm())});
      });
    }
    return 0;
  });
}

std::optional<System::CarriedDepth> System::DepthInFirstKeyframe(double min_coverage) const {
  if (store_.size() == 0 || stats_.reinitialisations > 0) return std::nullopt;
  const int current = mapping_->current();
  return store_.Locked([&](const auto& slots) -> std::optional<CarriedDepth> {
    const std::shared_ptr<const Keyframe> first = slots.front()->Full();
    const auto CountValid = [](const DepthMap& d) {
      return static_cast<double>(std::count(d.valid.begin(), d.valid.end(), uint8_t{1}));
    };
    const double first_valid = std::max(1.0, CountValid(first->depth));
    for (int i = current; i > 0; --i) {
      const KeyframeSlot& from = *slots[i];
      // S_first_from maps the keyframe's points (its units) into the first keyframe; in the
      // keyframe's units that is the rigid [R | t / s] the propagation expects.
      const Sim3 S_first_from = slots.front()->kf.S_w_kf.Inverse() * from.kf.S_w_kf;
      const SE3 T_first_from(S_first_from.so3(), S_first_from.translation() / S_first_from.scale());
      Keyframe into;
      into.frame = first->frame;
      depth::MakeKeyframeDepth(*from.Full(), T_first_from, options_.depth, &into);
      const double coverage = CountValid(into.depth) / first_valid;
      if (coverage >= min_coverage) return CarriedDepth{std::move(into.depth), from.id, coverage};
    }
    return CarriedDepth{first->depth, slots.front()->id, 1.0};
  });
}

void System::SetInitialDepth(DepthMap depth) {
  if (depth.width != options_.camera.width || depth.height != options_.camera.height ||
      depth.size() != static_cast<size_t>(depth.width) * depth.height) {
    throw InputError("", 0,
                     "initial depth: expected a " + std::to_string(options_.camera.width) + "x" +
                         std::to_string(options_.camera.height) + " depth map");
  }
  initial_depth_ = std::move(depth);
}

}  // namespace rsslam::system
