// One window optimisation (window/window.h) at the size: 7 keyframes of 640×480, 9 frames
// apart on the simulator's slow preset, 2000 points with exact depth, the poses perturbed by
// 5 mm / 0.2°, up to 6 Levenberg–Marquardt iterations; global shutter and rolling shutter (30 ms
// readout: velocities estimated, and held at the motion into each keyframe as `rsslam run
// --backend window` holds them in `aware` mode). Reports the time of one Optimize and, as counters,
// its cost per iteration and per residual evaluation (residuals × (iterations + 1) energy passes).
//   build/bench/window/bench_window --benchmark_min_time=2
#include <benchmark/benchmark.h>

#include <memory>
#include <random>
#include <vector>

#include "rsslam/testing/depth_util.h"
#include "rsslam/testing/tracking_scene.h"
#include "rsslam/tracking/rs_projection.h"
#include "rsslam/window/window.h"

namespace rsslam::window {
namespace {

constexpr int kKeyframes = 7, kFrameStep = 9, kPoints = 2000;

struct Data {
  depth::testing::TestSequence seq{640, 480};
  std::vector<ImageF> images;
  std::vector<DepthMap> depths;
  Data() {
    for (int k = 0; k < kKeyframes; ++k) {
      const depth::testing::RenderedView v = seq.View(k * kFrameStep);
      images.push_back(v.frame.image(0));
      depths.push_back(testing::SemiDenseDepth(images.back(), v.z_depth, 8.0f));
    }
  }
};

const Data& GetData() {
  static const std::unique_ptr<Data> data = std::make_unique<Data>();
  return *data;
}

enum class Setup { kGlobal, kRollingEstimated, kRollingHeld };

Window MakeWindow(Setup setup, int num_threads) {
  const Data& d = GetData();
  RollingShutterTiming timing;
  timing.readout_s = setup == Setup::kGlobal ? 0.0 : 0.03;
  WindowOptions options;
  options.num_threads = num_threads;
  Window w(options, d.seq.camera(), timing, setup == Setup::kRollingEstimated, false);
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1);
  for (int k = 0; k < kKeyframes; ++k) {
    Vec6 xi;
    xi << 0.005 * n(rng), 0.005 * n(rng), 0.005 * n(rng), 0.0035 * n(rng), 0.0035 * n(rng),
        0.0035 * n(rng);
    const int frame = k * kFrameStep;
    const double t_s = frame / depth::testing::TestSequence::kFrameRateHz;
    const SE3 T_W_k = d.seq.T_w_c(frame) * (k > 0 ? SE3::Exp(xi) : SE3());
    Vec6 velocity = Vec6::Zero();
    if (setup == Setup::kRollingHeld) {
      const double dt = 1.0 / depth::testing::TestSequence::kFrameRateHz;
      velocity = VelocityBetween(t_s - dt, d.seq.T_w_c(frame - 1), t_s, d.seq.T_w_c(frame));
    }
    w.AddFrame(k, t_s, T_W_k, 1.0, d.images[k], velocity);
  }
  // A sixth of the grid's cells has no converged estimate: ask for more to get about kPoints.
  for (int k = 0; k < kKeyframes; ++k) w.AddPoints(k, d.depths[k], 6 * kPoints / 5 / kKeyframes);
  return w;
}

// The argument is WindowOptions::num_threads (1: the one-core figure).
void Optimize(benchmark::State& state, Setup setup) {
  const Window start = MakeWindow(setup, static_cast<int>(state.range(0)));
  double iterations = 0, residual_passes = 0, runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Window w = start;
    state.ResumeTiming();
    const OptimizeReport r = w.Optimize();
    benchmark::DoNotOptimize(r.energy_after);
    iterations += r.iterations;
    residual_passes += static_cast<double>(r.residuals) * (r.iterations + 1);
    runs += 1;
  }
  state.counters["points"] = static_cast<double>(start.points().size());
  state.counters["iterations"] = iterations / runs;
  state.counters["per_iteration"] =
      benchmark::Counter(iterations, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["per_residual"] = benchmark::Counter(
      residual_passes, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_WindowOptimizeGlobalShutter(benchmark::State& state) { Optimize(state, Setup::kGlobal); }
void BM_WindowOptimizeRollingShutter(benchmark::State& state) {
  Optimize(state, Setup::kRollingEstimated);
}
void BM_WindowOptimizeRollingShutterVelocitiesHeld(benchmark::State& state) {
  Optimize(state, Setup::kRollingHeld);
}
// Wall time: with two threads the main thread's CPU time would leave the other's out.
BENCHMARK(BM_WindowOptimizeGlobalShutter)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WindowOptimizeRollingShutter)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WindowOptimizeRollingShutterVelocitiesHeld)
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rsslam::window

BENCHMARK_MAIN();
