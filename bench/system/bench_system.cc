// Speed of the whole system on a 640×480 `medium` sequence (as `rsslam simulate --preset medium
// --seed 1`: global-shutter frames at 30 Hz, grey values rounded to 8 bits as the PNGs are),
// with each runner. Targets: threaded ≥ 60 frames/s on 2 cores, synchronous ≥ 30 frames/s.
//   build/bench/system/bench_system [--benchmark_filter=Sync]      (RSSLAM_BENCH_FRAMES=150)
// The sequence is rendered once (not timed). One iteration = one System fed every frame, then
// Finish() (the last keyframe's constraints and the final graph solve).
// Counters:
//   frames/s       wall clock (the threaded runner uses three threads: real time is the measure)
//   cpu_ms/frame   CPU time of the whole process per frame (all threads; what a loaded machine
//                  does not distort)
//   track_ms, depth_ms, view_ms, snapshot_ms, keyframe_ms, constraints_ms, graph_ms
//                  per-frame stage times (SystemStats::times, wall clock inside each stage;
//                  view_ms: the views tracking uses, their tracking references; snapshot_ms:
//                  threaded, the depth copies the mapping thread publishes for them)
//   ate_mm         ATE RMSE after Sim(3) alignment (eval module), millimetres
//   lost, keyframes, loops  frames lost, keyframes made, loop constraints accepted
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "rsslam/eval/evaluate.h"
#include "rsslam/sim/sim.h"
#include "rsslam/system/system.h"

namespace {

using namespace rsslam;

struct Sequence {
  PinholeCamera camera;
  std::vector<double> t_s;
  std::vector<ImageF> images;
  Trajectory ground_truth;
};

int NumFrames() {
  const char* env = std::getenv("RSSLAM_BENCH_FRAMES");
  const int n = env ? std::atoi(env) : 150;
  return std::max(n, 10);
}

const Sequence& Medium() {
  static const Sequence seq = [] {
    Sequence s;
    s.camera = PinholeCamera::Centred(640, 480, 500);
    sim::SceneOptions so;
    so.seed = 1;
    sim::MotionOptions mo;
    mo.preset = sim::MotionPreset::kMedium;
    mo.seed = 1;
    const int frames = NumFrames();
    mo.duration_s = (frames - 1) / 30.0;
    sim::RenderOptions ro;
    ro.noise_seed = 1;
    const sim::Scene scene = sim::Scene::Build(so);
    const sim::ContinuousTrajectory traj = sim::MakeTrajectory(mo, scene);
    const sim::Renderer renderer(scene, s.camera, ro);
    for (int k = 0; k < frames; ++k) {
      const double t = k / 30.0;
      sim::FrameEffects fx;
      fx.noise_key = static_cast<uint64_t>(k);
      ImageF image = renderer.RenderGlobalShutter(traj.T_w_c(t), fx).image;
      for (int y = 0; y < image.height(); ++y) {
        float* row = image.row(y);
        for (int x = 0; x < image.width(); ++x) row[x] = std::clamp(std::round(row[x]), 0.f, 255.f);
      }
      s.t_s.push_back(t);
      s.images.push_back(std::move(image));
      s.ground_truth.push_back({t, traj.T_w_c(t)});
    }
    return s;
  }();
  return seq;
}

double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double AteM(const Trajectory& gt, const Trajectory& est) { return eval::AteRmseM(gt, est); }

// range(0): 0 synchronous, 1 threaded.
void BM_System(benchmark::State& state) {
  const Sequence& seq = Medium();
  system::SystemOptions options;
  options.camera = seq.camera;
  options.seed = 0;
  options.runner.mode =
      state.range(0) != 0 ? system::RunnerMode::kThreaded : system::RunnerMode::kSynchronous;
  system::SystemStats stats;
  double cpu_s = 0, ate_m = 0;
  int64_t frames = 0;
  for (auto _ : state) {
    const double cpu0 = ProcessCpuSeconds();
    system::System slam(options);
    for (size_t k = 0; k < seq.images.size(); ++k) {
      slam.Feed(static_cast<int64_t>(k), seq.t_s[k], seq.images[k]);
    }
    slam.Finish();
    cpu_s += ProcessCpuSeconds() - cpu0;
    frames += static_cast<int64_t>(seq.images.size());
    state.PauseTiming();
    stats = slam.stats();
    ate_m = AteM(seq.ground_truth, slam.FrameTrajectory());
    state.ResumeTiming();
  }
  const double per_frame_ms = 1e3 / static_cast<double>(stats.frames);
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["cpu_ms/frame"] = 1e3 * cpu_s / static_cast<double>(frames);
  state.counters["track_ms"] = (stats.times.track_s + stats.times.rectify_s) * per_frame_ms;
  state.counters["depth_ms"] = stats.times.depth_s * per_frame_ms;
  state.counters["view_ms"] = stats.times.view_s * per_frame_ms;
  state.counters["snapshot_ms"] = stats.times.snapshot_s * per_frame_ms;
  state.counters["keyframe_ms"] = stats.times.keyframe_s * per_frame_ms;
  state.counters["constraints_ms"] = stats.times.constraints_s * per_frame_ms;
  state.counters["graph_ms"] = stats.times.graph_s * per_frame_ms;
  state.counters["ate_mm"] = 1e3 * ate_m;
  state.counters["lost"] = static_cast<double>(stats.lost);
  state.counters["keyframes"] = static_cast<double>(stats.keyframes);
  state.counters["loops"] = static_cast<double>(stats.loop_constraints);
}
BENCHMARK(BM_System)
    ->ArgName("threaded")
    ->Arg(0)
    ->Arg(1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
