#include "rsslam/system/runner.h"

#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "rsslam/util/bounded_queue.h"
#include "rsslam/util/thread_priority.h"
#include "rsslam/util/timer.h"

namespace rsslam::system {
namespace {

class SyncRunner : public Runner {
 public:
  SyncRunner(KeyframeStore* store, MappingStage* mapping, GraphStage* graph,
             KeyframeMade on_keyframe)
      : store_(store), mapping_(mapping), graph_(graph), on_keyframe_(std::move(on_keyframe)) {}

  std::shared_ptr<const KeyframeView> LatestView(const KeyframeView* current) override {
    const KeyframeSlot& slot = *store_->Slot(mapping_->current());
    if (current && current->id == slot.id && !slot.reference_dirty) return nullptr;
    return mapping_->View(/*snapshot=*/false);
  }
  void Dispatch(MappingJob job, int /*tracked_against*/, FrameResult* r) override {
    const MappingStage::Outcome out = mapping_->Map(job);
    if (out.graph) {
      graph_->Process(*out.graph);
      on_keyframe_(out.keyframe_id, job.t_s);
    }
    if (job.new_keyframe) r->keyframe_id = out.keyframe_id;
  }
  void WaitIdle() override {}
  void PublishCurrent() override {}
  void Finish() override {}

 private:
  KeyframeStore* store_;
  MappingStage* mapping_;
  GraphStage* graph_;
  KeyframeMade on_keyframe_;
};

class ThreadedRunner : public Runner {
 public:
  ThreadedRunner(const SystemOptions& options, MappingStage* mapping, GraphStage* graph,
                 SystemStats* stats, KeyframeMade on_keyframe)
      : options_(options),
        mapping_(mapping),
        graph_(graph),
        stats_(stats),
        on_keyframe_(std::move(on_keyframe)),
        mapping_queue_(options.runner.mapping_queue_frames),
        // Keyframes come a few per second: the graph queue never needs to push back.
        graph_queue_(1024) {
    mapping_thread_ = std::thread([this] { MappingLoop(); });
    graph_thread_ = std::thread([this] { GraphLoop(); });
  }
  ~ThreadedRunner() override {
    mapping_queue_.Close();
    if (mapping_thread_.joinable()) mapping_thread_.join();
    graph_queue_.Close();
    if (graph_thread_.joinable()) graph_thread_.join();
  }

  std::shared_ptr<const KeyframeView> LatestView(const KeyframeView* /*current*/) override {
    std::shared_ptr<const KeyframeView> next;
    {
      std::lock_guard<std::mutex> lock(view_mutex_);
      next = published_;
    }
    if (next == synced_) return nullptr;
    synced_ = next;
    // The tracking thread builds the snapshot's reference: mapping, the slower stage, does the
    // depth updates alone.
    Stopwatch watch;
    auto view = std::make_shared<KeyframeView>(*next);
    view->reference = std::make_shared<const TrackingReference>(TrackingReference::Build(
        *next->images, *next->depth, options_.camera, options_.tracking.reference));
    stats_->times.view_s += watch.ElapsedSeconds();
    return view;
  }

  void Dispatch(MappingJob job, int tracked_against, FrameResult* r) override {
    AddJob(/*mapping=*/true);
    // When mapping falls behind, the oldest queued depth update makes room (the newer frame
    // replaces it: similar views, a longer baseline); a keyframe request and the bootstrap's
    // updates (the random depth needs every frame) are never dropped.
    const bool request = job.new_keyframe;
    int evicted = 0;
    const bool queued = mapping_queue_.PushEvicting(
        std::move(job), [](const MappingJob& j) { return j.droppable; }, &evicted);
    for (int i = 0; i < evicted + (queued ? 0 : 1); ++i) JobDone(/*mapping=*/true);
    stats_->depth_dropped_queue_full += evicted;
    if (request) {
      std::unique_lock<std::mutex> lock(view_mutex_);
      view_cv_.wait(lock, [&] {
        return published_->id != tracked_against && published_->parent == tracked_against;
      });
      r->keyframe_id = published_->id;
    }
    const int max_lag = options_.runner.max_mapping_lag_frames;
    if (max_lag >= 0) {
      std::unique_lock<std::mutex> lock(idle_mutex_);
      idle_cv_.wait(lock, [&] { return mapping_jobs_in_flight_ <= max_lag; });
    }
  }

  void WaitIdle() override {
    std::unique_lock<std::mutex> lock(idle_mutex_);
    idle_cv_.wait(lock, [&] { return jobs_in_flight_ == 0; });
  }

  void PublishCurrent() override { Publish(); }

  void Finish() override {
    // Mapping drains its queue and closes the graph queue, which drains.
    mapping_queue_.Close();
    mapping_thread_.join();
    graph_thread_.join();
    if (worker_error_) std::rethrow_exception(worker_error_);
  }

 private:
  void Publish() {
    std::shared_ptr<const KeyframeView> view = mapping_->View(/*snapshot=*/true);
    std::lock_guard<std::mutex> lock(view_mutex_);
    published_ = std::move(view);
    view_cv_.notify_all();
  }
  void AddJob(bool mapping) {
    std::lock_guard<std::mutex> lock(idle_mutex_);
    ++jobs_in_flight_;
    if (mapping) ++mapping_jobs_in_flight_;
  }
  void JobDone(bool mapping) {
    std::lock_guard<std::mutex> lock(idle_mutex_);
    --jobs_in_flight_;
    if (mapping) --mapping_jobs_in_flight_;
    idle_cv_.notify_all();
  }
  template <class F>
  void Guarded(F f) {
    try {
      f();
    } catch (...) {
      std::lock_guard<std::mutex> lock(idle_mutex_);
      if (!worker_error_) worker_error_ = std::current_exception();
    }
  }
  void MappingLoop() {
    while (std::optional<MappingJob> job = mapping_queue_.Pop()) {
      Guarded([&] {
        const MappingStage::Outcome out = mapping_->Map(*job);
        if (out.graph) {
          Publish();
          AddJob(/*mapping=*/false);
          graph_queue_.Push(*out.graph);
          on_keyframe_(out.keyframe_id, job->t_s);
        } else if (out.depth_changed) {
          Publish();  // tracking then aligns against depth at most one update old
        }
      });
      JobDone(/*mapping=*/true);
    }
    graph_queue_.Close();  // end of stream travels on
  }
  void GraphLoop() {
    LowerThisThreadPriority(options_.runner.graph_thread_nice);
    while (std::optional<GraphJob> job = graph_queue_.Pop()) {
      Guarded([&] { graph_->Process(*job, /*more_waiting=*/graph_queue_.size() > 0); });
      JobDone(/*mapping=*/false);
    }
  }

  const SystemOptions& options_;
  MappingStage* mapping_;
  GraphStage* graph_;
  SystemStats* stats_;
  KeyframeMade on_keyframe_;
  BoundedQueue<MappingJob> mapping_queue_;
  BoundedQueue<GraphJob> graph_queue_;
  std::thread mapping_thread_, graph_thread_;
  std::mutex idle_mutex_;
  std::condition_variable idle_cv_;
  int jobs_in_flight_ = 0, mapping_jobs_in_flight_ = 0;
  std::exception_ptr worker_error_;  // the first exception of a worker, rethrown by Finish
  std::mutex view_mutex_;
  std::condition_variable view_cv_;                // a view was published
  std::shared_ptr<const KeyframeView> published_;  // mapping's latest
  std::shared_ptr<const KeyframeView> synced_;     // the one tracking's view was built from
};

}  // namespace

std::unique_ptr<Runner> MakeRunner(const SystemOptions& options, KeyframeStore* store,
                                   MappingStage* mapping, GraphStage* graph, SystemStats* stats,
                                   KeyframeMade on_keyframe) {
  if (options.runner.mode == RunnerMode::kThreaded) {
    return std::make_unique<ThreadedRunner>(options, mapping, graph, stats,
                                            std::move(on_keyframe));
  }
  return std::make_unique<SyncRunner>(store, mapping, graph, std::move(on_keyframe));
}

}  // namespace rsslam::system
