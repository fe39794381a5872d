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

// range(0): supersample; range(1): 1 = supersample every pixel; range(2): 1 = rolling shutter.
void BM_Render(benchmark::State& state) {
  RenderOptions ro;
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
    ->ArgNames({"ss", "all", "rs"})
    ->Args({1, 0, 0})
    ->Args({2, 0, 0})
    ->Args({2, 0, 1})
    ->Args({2, 1, 0})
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

}  // namespace

BENCHMARK_MAIN();
