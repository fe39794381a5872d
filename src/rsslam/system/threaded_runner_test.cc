// The threaded runner against the synchronous one on the same simulated frames: every frame gets
// a result, in order, and is accounted for by exactly one mapping outcome; nothing is lost; in
// lockstep (tracking waits for every update) without loop closure it reproduces the synchronous
// trajectory exactly, which checks the hand-over between the stages (motion model and poses
// moved into new keyframes, views, odometry edges). The accuracy bound of the default threaded
// run (within 1.5× the synchronous ATE) is checked on 640×480 sequences in tests/run.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "rsslam/eval/evaluate.h"
#include "rsslam/sim/sim.h"
#include "rsslam/system/system.h"
#include "rsslam/testing/system_sequence.h"

namespace rsslam::system {
namespace {

using Sequence = testing::TestSequence;

// Global-shutter frames of a simulator preset at 320×240 (cheap enough for a test).
const Sequence& Frames(sim::MotionPreset preset, int frames) {
  static std::map<std::pair<int, int>, Sequence> cache;
  Sequence& seq = cache[{static_cast<int>(preset), frames}];
  if (seq.images.empty()) seq = testing::RenderTestSequence(preset, frames);
  return seq;
}

class CountingObserver : public Observer {
 public:
  void OnFrame(const FrameResult& r) override {
    ++frames;
    tracked += r.tracked();
    in_order = in_order && r.index == last_index + 1;
    last_index = r.index;
  }
  int frames = 0, tracked = 0;
  int64_t last_index = -1;
  bool in_order = true;
};

struct RunResult {
  SystemStats stats;
  Trajectory trajectory;
  int observed = 0;
  bool in_order = false;
  double ate_m = 0;
};

double Ate(const Trajectory& gt, const Trajectory& est) { return eval::AteRmseM(gt, est); }

// Holds the mapping thread for a while after each keyframe it makes (OnKeyframe comes from it):
// tracking, never waiting with an unbounded lag, meanwhile fills the mapping queue.
class SlowMapping : public Observer {
 public:
  void OnKeyframe(int id, double, const Sim3&) override {
    if (id > 0) std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
};

RunResult RunSystem(const Sequence& seq, SystemOptions options, Observer* extra = nullptr) {
  options.camera = seq.camera;
  options.seed = 1;
  CountingObserver observer;
  RunResult out;
  {
    System slam(options);
    slam.AddObserver(&observer);
    if (extra) slam.AddObserver(extra);
    for (size_t k = 0; k < seq.images.size(); ++k) slam.Feed(k, seq.t_s[k], seq.images[k]);
    slam.Finish();
    out.stats = slam.stats();
    out.trajectory = slam.FrameTrajectory();
  }
  out.observed = observer.frames;
  out.in_order = observer.in_order;
  out.ate_m = Ate(seq.ground_truth, out.trajectory);
  return out;
}

SystemOptions Threaded(int max_lag, int queue_frames) {
  SystemOptions o;
  o.runner.mode = RunnerMode::kThreaded;
  o.runner.max_mapping_lag_frames = max_lag;
  o.runner.mapping_queue_frames = queue_frames;
  return o;
}

// Every tracked frame that was not a (re)initialisation or a relocalisation went to exactly one
// mapping outcome.
void ExpectEveryFrameAccountedFor(const SystemStats& s) {
  const int64_t outcomes = s.depth_updates + s.depth_skipped + s.depth_dropped_queue_full +
                           s.depth_dropped_stale + (s.keyframes - 1);
  EXPECT_EQ(outcomes, s.tracked - 1 - s.relocalised - s.reinitialisations)
      << "frames " << s.frames << " tracked " << s.tracked << " lost " << s.lost << " relocalised "
      << s.relocalised << " reinitialisations " << s.reinitialisations << " keyframes "
      << s.keyframes << " updates " << s.depth_updates << " skipped " << s.depth_skipped;
}

// No frame lost on the way: each one reported once, in order, tracked, and in the trajectory.
void ExpectNoFrameLost(const RunResult& r, int frames) {
  EXPECT_EQ(r.stats.frames, frames);
  EXPECT_EQ(r.observed, frames);
  EXPECT_TRUE(r.in_order);
  EXPECT_EQ(r.stats.lost, 0);
  EXPECT_EQ(static_cast<int>(r.trajectory.size()), frames);
  EXPECT_GT(r.stats.keyframes, 1);  // new-keyframe requests are never dropped
  ExpectEveryFrameAccountedFor(r.stats);
}

void Print(const char* name, const RunResult& r) {
  std::printf(
      "%s: ATE %.4f m, %lld keyframes, %lld depth updates, dropped %lld (queue full) + "
      "%lld (stale)\n",
      name, r.ate_m, static_cast<long long>(r.stats.keyframes),
      static_cast<long long>(r.stats.depth_updates),
      static_cast<long long>(r.stats.depth_dropped_queue_full),
      static_cast<long long>(r.stats.depth_dropped_stale));
}

TEST(ThreadedRunner, DefaultRunnerLosesNoFrame) {
  const Sequence& seq = Frames(sim::MotionPreset::kSlow, 100);
  const RunResult sync = RunSystem(seq, SystemOptions{});
  const RunResult threaded = RunSystem(seq, Threaded(1, 2));
  Print("sync", sync);
  Print("threaded", threaded);
  ASSERT_EQ(sync.stats.lost, 0);
  EXPECT_EQ(sync.stats.depth_dropped_queue_full + sync.stats.depth_dropped_stale, 0);
  ExpectEveryFrameAccountedFor(sync.stats);
  ExpectNoFrameLost(threaded, 100);
  // With at most one frame of lag the queue never fills: nothing is dropped.
  EXPECT_EQ(threaded.stats.depth_dropped_queue_full, 0);
}

TEST(ThreadedRunner, UnboundedLagDropsOldUpdatesButNoFrame) {
  // A one-place queue and no waiting: mapping falls behind (held after each keyframe) and old
  // depth updates make room, while every frame is still tracked and written.
  const Sequence& seq = Frames(sim::MotionPreset::kMedium, 60);
  SlowMapping slow;
  const RunResult threaded = RunSystem(seq, Threaded(-1, 1), &slow);
  Print("threaded, unbounded lag", threaded);
  EXPECT_GT(threaded.stats.keyframes, 1);
  EXPECT_GT(threaded.stats.depth_dropped_queue_full, 0);
  ExpectNoFrameLost(threaded, 60);
}

TEST(ThreadedRunner, LockstepWithoutLoopClosureReproducesTheSynchronousTrajectory) {
  const Sequence& seq = Frames(sim::MotionPreset::kMedium, 60);
  SystemOptions sync_options;
  sync_options.loop.enabled = false;
  SystemOptions lockstep = Threaded(0, 2);
  lockstep.loop.enabled = false;
  const RunResult sync = RunSystem(seq, sync_options);
  const RunResult threaded = RunSystem(seq, lockstep);
  Print("sync", sync);
  Print("threaded lockstep", threaded);
  EXPECT_GT(sync.stats.keyframes, 2);  // the hand-over to new keyframes is exercised
  ASSERT_EQ(sync.trajectory.size(), threaded.trajectory.size());
  for (size_t i = 0; i < sync.trajectory.size(); ++i) {
    EXPECT_EQ(sync.trajectory[i].t, threaded.trajectory[i].t);
    EXPECT_EQ(sync.trajectory[i].T_w_c.matrix(), threaded.trajectory[i].T_w_c.matrix()) << i;
  }
}

TEST(ThreadedRunner, DestroyingWithoutFinishJoinsTheThreads) {
  const Sequence& seq = Frames(sim::MotionPreset::kSlow, 30);
  SystemOptions options;
  options.camera = seq.camera;
  options.runner.mode = RunnerMode::kThreaded;
  options.runner.mapping_queue_frames = 1;
  auto slam = std::make_unique<System>(options);
  for (size_t k = 0; k < seq.images.size(); ++k) {
    EXPECT_TRUE(slam->Feed(k, seq.t_s[k], seq.images[k]).tracked()) << k;
  }
  slam.reset();  // must return (threads closed and joined), not hang or crash
  SUCCEED();
}

}  // namespace
}  // namespace rsslam::system
