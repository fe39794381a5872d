// Cost of the pose-graph solve after one new keyframe, as the map grows: the whole graph against
// the newest 50 keyframes (LoopOptions::active_keyframes), on a synthetic map shaped like the
// slow preset's long runs (a camera circling a room: each keyframe has its odometry edge and
// three constraints to keyframes seen before, about 4 edges per keyframe as in the 18 000-frame
// run's 3774 edges over 971 keyframes).
//   build/bench/graph/bench_pose_graph
// The graph is solved once (not timed); each iteration then adds noise to the newest keyframe's
// pose, as tracking hands it over, and solves again from there. Counters: iterations (Ceres'
// per solve), edges (entering the solve).
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "rsslam/optim/pose_graph.h"

namespace rsslam::optim {
namespace {

struct Map {
  std::map<int, Sim3> S_w_kf;
  std::vector<PoseGraphEdge> edges;
};

Map MakeMap(int keyframes) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.002);
  const auto truth = [](int i) {
    const double a = 0.05 * i;  // a lap every 126 keyframes
    return Sim3(SO3::Exp(Vec3(0, a, 0)), 1.0, Vec3(2 * std::cos(a), 0.2 * std::sin(0.3 * a),
                                                   2 * std::sin(a)));
  };
  const auto measured = [&](int i, int j) {
    Vec7 z;
    for (int k = 0; k < 7; ++k) z(k) = noise(rng);
    PoseGraphEdge e;
    e.from = i;
    e.to = j;
    e.S_from_to = Sim3::Exp(z) * (truth(i).Inverse() * truth(j));
    e.information = 1e4 * Mat7::Identity();
    return e;
  };
  Map m;
  for (int i = 0; i < keyframes; ++i) {
    m.S_w_kf[i] = truth(i);
    if (i == 0) continue;
    m.edges.push_back(measured(i - 1, i));
    // Keyframes seen before at the same place: a lap (126) back, else the near past.
    for (const int back : {2, 126, 252}) {
      if (i - back >= 0) m.edges.push_back(measured(i - back, i));
    }
  }
  OptimisePoseGraph(m.edges, {0}, PoseGraphOptions{}, &m.S_w_kf);
  return m;
}

void BM_SolveAfterANewKeyframe(benchmark::State& state) {
  const int keyframes = static_cast<int>(state.range(0));
  const int active = static_cast<int>(state.range(1));  // 0: the whole graph
  const Map map = MakeMap(keyframes);
  std::set<int> movable;
  for (int id = 1; id < keyframes; ++id) {
    if (active == 0 || id >= keyframes - active) movable.insert(id);
  }
  int edges = 0;
  for (const PoseGraphEdge& e : map.edges) edges += movable.count(e.from) || movable.count(e.to);
  const Sim3 nudge = Sim3::Exp((Vec7() << 0.01, -0.01, 0.005, 0.002, 0.003, -0.002, 0.01).finished());
  double iterations = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::map<int, Sim3> poses = map.S_w_kf;
    poses[keyframes - 1] = nudge * poses[keyframes - 1];
    state.ResumeTiming();
    iterations += OptimisePoseGraphPart(map.edges, movable, PoseGraphOptions{}, &poses).iterations;
  }
  state.counters["iterations"] = iterations / static_cast<double>(state.iterations());
  state.counters["edges"] = edges;
}

BENCHMARK(BM_SolveAfterANewKeyframe)
    ->ArgNames({"keyframes", "active"})
    ->Args({200, 0})
    ->Args({1000, 0})
    ->Args({5000, 0})
    ->Args({200, 50})
    ->Args({1000, 50})
    ->Args({5000, 50})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rsslam::optim

BENCHMARK_MAIN();
