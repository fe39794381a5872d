// Rendering speed of the simulator (target: >= 30 frames/s at 640×480 with anti-aliasing).
//   build/bench/sim/bench_sim --benchmark_filter=Render
// "frames/s" is wall-clock frames per second with all cores (the render threads).
#include <benchmark/benchmark.h>

#include "rsslam/sim/sim.h"

namespace {

using namespace rsslam;
using namespace rsslam::sim;

const Scene& RoomScene() {
  static const Scene scene = Scene::Build(SceneOptions{});
  return scene;
}

PinholeCamera Vga() {
  PinholeCamera c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 500;
  c.cx = 319.5;
  c.cy = 239.5;
  return c;
}

// range(0): supersample; range(1): 1 = supersample every pixel; range(2): 1 = rolling shutter;
// range(3): render threads (0 = all cores). With one thread, CPU time is the cost of a frame on
// one core whatever else the machine runs.
void BM_Render(benchmark::State& state) {
  RenderOptions ro;
  ro.num_threads = static_cast<int>(state.range(3));
  ro.supersample = static_cast<int>(state.range(0));
  ro.supersample_all = state.range(1) != 0;
  const bool rolling = state.range(2) != 0;
  Renderer renderer(RoomScene(), Vga(), ro);
  MotionOptions mo;
  mo.preset = MotionPreset::kMedium;
  mo.duration_s = 30.0;
  const ContinuousTrajectory traj = MakeTrajectory(mo, RoomScene());
  auto pose = [&](double t) { return traj.T_w_c(t); };
  int k = 0;
  for (auto _ : state) {
    const double t = (k++ % 800) / 30.0;
    if (rolling) {
      benchmark::DoNotOptimize(renderer.RenderRollingShutter(pose, t, 0.03, FrameEffects{}));
    } else {
      benchmark::DoNotOptimize(renderer.RenderGlobalShutter(traj.T_w_c(t)));
    }
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Render)
    ->ArgNames({"ss", "all", "rs", "threads"})
    ->Args({1, 0, 0, 0})
    ->Args({2, 0, 0, 0})
    ->Args({2, 0, 1, 0})
    ->Args({2, 1, 0, 0})
    ->Args({2, 0, 0, 1})
    ->Args({2, 0, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_BuildScene(benchmark::State& state) {
  for (auto _ : state) {
    SceneOptions so;
    so.layout = state.range(0) == 0 ? SceneLayout::kRoom : SceneLayout::kBoxes;
    benchmark::DoNotOptimize(Scene::Build(so));
  }
}
BENCHMARK(BM_BuildScene)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// Not a speed: the presets' actual motion, measured from 60 s trajectories (reported as counters).
void BM_MotionStats(benchmark::State& state) {
  MotionOptions mo;
  mo.preset = static_cast<MotionPreset>(state.range(0));
  mo.duration_s = 60.0;
  MotionStats s;
  for (auto _ : state) s = MeasureMotion(MakeTrajectory(mo, RoomScene()), 1e-3);
  state.counters["mean_m/s"] = s.mean_linear_mps;
  state.counters["max_m/s"] = s.max_linear_mps;
  state.counters["mean_deg/s"] = s.mean_angular_dps;
  state.counters["max_deg/s"] = s.max_angular_dps;
}
BENCHMARK(BM_MotionStats)
    ->ArgName("preset(slow,medium,fast,shake,loop)")
    ->DenseRange(0, 4)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
