// The graph stage's solve schedule: one solve per keyframe when nothing waits behind it (the
// sync runner), one for a whole batch when the threaded runner's queue holds more.
#include "rsslam/system/graph_stage.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "rsslam/testing/keyframe_slot.h"

namespace rsslam::system {
namespace {

constexpr int kWidth = 160, kHeight = 120;

// Keyframe `id` a step along x from its parent.
std::unique_ptr<KeyframeSlot> Slot(int id) {
  auto slot = testing::RetiredSlot(id, kWidth, kHeight);
  slot->parent = id - 1;
  slot->kf.S_w_kf = Sim3(SO3(), 1.0, Vec3(0.05 * id, 0, 0));
  return slot;
}

GraphJob Job(int new_id) {
  GraphJob job;
  job.new_id = new_id;
  job.finished_id = new_id - 1;
  job.odometry.from = new_id - 1;
  job.odometry.to = new_id;
  job.odometry.S_from_to = Sim3(SO3(), 1.0, Vec3(0.05, 0, 0));
  return job;
}

struct Graph {
  explicit Graph(int keyframes, int active_keyframes = 50) : stage(options, &store, &stats) {
    options.loop.active_keyframes = active_keyframes;
    options.camera = PinholeCamera::Centred(kWidth, kHeight, 0.8 * kWidth);  // as the slots'
    for (int id = 0; id < keyframes; ++id) store.Add(Slot(id));
    stage.StartMap(0);
  }
  SystemOptions options;
  KeyframeStore store;
  SystemStats stats;
  GraphStage stage;
};

TEST(GraphStage, SolvesAfterEveryKeyframeWhenNoneWaitsAndOnceForAQueuedBatch) {
  Graph every(7), batch(7);
  for (int id = 1; id < 7; ++id) {
    every.stage.Process(Job(id), /*more_waiting=*/false);
    batch.stage.Process(Job(id), /*more_waiting=*/id < 6);
  }
  EXPECT_EQ(every.stats.graph_optimisations, 6);
  EXPECT_EQ(batch.stats.graph_optimisations, 1);
  // The batch's constraints were all searched all the same: every keyframe but the newest is
  // finished, and the two graphs hold the same edges.
  for (int id = 0; id < 6; ++id) EXPECT_TRUE(batch.store.Slot(id)->finished) << id;
  EXPECT_FALSE(batch.store.Slot(6)->finished);
  EXPECT_EQ(batch.stats.graph_edges, every.stats.graph_edges);
  EXPECT_EQ(batch.stats.sim3_constraints + batch.stats.rejected_constraints,
            every.stats.sim3_constraints + every.stats.rejected_constraints);
}

// The newest keyframe's edge to its parent says it lies further along than tracking put it: the
// solve after it moves the newest 3 keyframes only, the final one is of the whole graph.
TEST(GraphStage, ASolveAfterAKeyframeMovesTheNewestOnlyAndTheLastOneTheWholeGraph) {
  Graph g(7, /*active_keyframes=*/3);
  for (int id = 1; id < 6; ++id) g.stage.Process(Job(id));
  std::vector<Sim3> before;
  for (int id = 0; id < 7; ++id) before.push_back(g.store.PoseOf(id));
  GraphJob last = Job(6);
  optim::PoseGraphEdge further = last.odometry;
  further.S_from_to = Sim3(SO3(), 1.0, Vec3(0.09, 0, 0));
  further.information = 1e4 * Mat7::Identity();
  last.window_edges = {further};
  // Whole while the map had at most 3 keyframes after the first (newest ids 1, 2, 3).
  EXPECT_EQ(g.stats.graph_whole_solves, 3);
  g.stage.Process(last);
  EXPECT_EQ(g.stats.graph_whole_solves, 3);
  for (int id = 0; id < 4; ++id) {
    EXPECT_EQ((g.store.PoseOf(id).Inverse() * before[id]).Log().norm(), 0.0) << id;
  }
  EXPECT_GT((g.store.PoseOf(6).Inverse() * before[6]).Log().norm(), 0.01);
  g.stage.Finish(6, nullptr);
  EXPECT_EQ(g.stats.graph_whole_solves, 4);
  EXPECT_EQ(g.stats.graph_optimisations, 8);  // one per keyframe, the last one's, the whole one
}

}  // namespace
}  // namespace rsslam::system
