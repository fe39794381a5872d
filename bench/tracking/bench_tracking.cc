// Speed of direct alignment at 640×480 with a ~50 000-point semi-dense keyframe (the target:
// ≤ 4 ms per tracked frame on one core). Run on one core:
//   taskset -c 0 build/bench/tracking/bench_tracking
// Counters: per-level wall-clock and thread-CPU milliseconds, LM steps and residual evaluations
// of a tracked frame (l0_ms, l0_cpu_ms, l0_its, l0_evals … l4_*; wall time is inflated on a
// loaded machine — read the CPU figures), the pose error, reference and frame-pyramid memory.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "rsslam/tracking/rs_se3_tracker.h"
#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/sim3_tracker.h"
#include "rsslam/testing/tracking_scene.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_reference.h"

namespace rsslam {
namespace {

constexpr int kTargetPoints = 50000;

struct Scene {
  PinholeCamera cam = testing::TestCamera(640, 480);
  testing::TestRoom room;
  SE3 T_w_kf = SE3(SO3::Exp(Vec3(0.02, -0.05, 0.01)), Vec3(0.1, -0.05, 0.2));
  SE3 T_kf_f = SE3(SO3::Exp(Vec3(0.01, 0.03, -0.02)), Vec3(0.04, -0.01, 0.03));
  ImageF kf_image, frame_image;
  DepthMap depth;
  TrackingReference ref;
  TrackingFrame frame;

  Scene() {
    const testing::TestRoom::View kv = room.Render(cam, T_w_kf, 2);
    kf_image = kv.image;
    // Gradient threshold chosen so the semi-dense map has ~kTargetPoints pixels.
    const ImageF mag = GradientMagnitude(kv.image);
    std::vector<float> m;
    for (int y = 1; y < mag.height() - 1; ++y) {
      for (int x = 1; x < mag.width() - 1; ++x) m.push_back(mag(x, y));
    }
    std::nth_element(m.begin(), m.end() - kTargetPoints, m.end());
    depth = testing::SemiDenseDepth(kv.image, kv.depth, *(m.end() - kTargetPoints));
    ref = TrackingReference::Build(kf_image, depth, cam);
    frame_image = room.Render(cam, T_w_kf * T_kf_f, 2).image;
    frame = TrackingFrame::Build(frame_image, cam, 5);
  }
  // A constant-velocity prediction's typical error: 1 cm and 1°.
  SE3 Guess() const {
    return T_kf_f * SE3(SO3::Exp(Vec3(0.01, -0.01, 0.01)), Vec3(0.006, -0.006, 0.006));
  }
};

const Scene& GetScene() {
  static const Scene* s = new Scene;
  return *s;
}

// Per-level means over the tracked frames: wall ms, CPU ms of the tracking thread (the figure
// to read on a loaded machine), LM steps and residual evaluations.
struct LevelCounters {
  std::vector<double> ms = std::vector<double>(5, 0.0), cpu_ms = ms, its = ms, evals = ms;
  int64_t frames = 0;
  void Add(const SE3TrackingResult& r) {
    for (const auto& l : r.levels) {
      ms[l.level] += l.time_s * 1e3;
      cpu_ms[l.level] += l.cpu_time_s * 1e3;
      its[l.level] += l.iterations;
      evals[l.level] += l.evaluations;
    }
    ++frames;
  }
  void Report(benchmark::State* state) const {
    for (int l = 0; l < 5; ++l) {
      const std::string p = "l" + std::to_string(l);
      state->counters[p + "_ms"] = ms[l] / frames;
      state->counters[p + "_cpu_ms"] = cpu_ms[l] / frames;
      state->counters[p + "_its"] = its[l] / frames;
      state->counters[p + "_evals"] = evals[l] / frames;
    }
  }
};

// Args: affine brightness on/off, Options::predicted_convergence on/off, Options::allow_avx2
// on/off (the AVX2 kernel runs only where the CPU has it: see the avx2_kernel counter).
void BM_TrackFrame(benchmark::State& state) {
  const Scene& s = GetScene();
  SE3Tracker::Options o;
  o.estimate_affine = state.range(0) != 0;
  o.schedule.predicted_convergence = state.range(1) != 0;
  o.allow_avx2 = state.range(2) != 0;
  SE3Tracker tracker(o);
  LevelCounters counters;
  bool lost = false;
  double err_t = 0, err_r = 0;
  for (auto _ : state) {
    const SE3TrackingResult r = tracker.Track(s.ref, s.frame, s.Guess());
    benchmark::DoNotOptimize(r.T_kf_f);
    counters.Add(r);
    lost = lost || r.lost;
    err_t = (r.T_kf_f.translation() - s.T_kf_f.translation()).norm();
    err_r = (r.T_kf_f.so3() * s.T_kf_f.so3().Inverse()).Log().norm() * 180.0 / M_PI;
  }
  counters.Report(&state);
  state.counters["points_l0"] = s.ref.level(0).num_points;
  state.counters["ref_MiB"] = s.ref.MemoryBytes() / (1024.0 * 1024.0);
  state.counters["err_mm"] = err_t * 1e3;
  state.counters["err_deg"] = err_r;
  state.counters["lost"] = lost ? 1 : 0;
  state.counters["avx2_kernel"] = o.allow_avx2 && SE3Tracker::Avx2KernelAvailable() ? 1 : 0;
}
BENCHMARK(BM_TrackFrame)
    ->Args({0, 0, 1})
    ->Args({0, 0, 0})
    ->Args({1, 0, 1})
    ->Args({0, 1, 1})
    ->ArgNames({"affine", "predicted_stop", "avx2"})
    ->Unit(benchmark::kMillisecond);

// The aware benchmarks' loop: one frame tracked per iteration (t_r 30 ms, zero velocity guess;
// `anchor`: the motion prior's earlier frame).
void RunAwareTracking(benchmark::State& state, RsSE3Tracker tracker,
                      const RsMotionAnchor& anchor = {}) {
  const Scene& s = GetScene();
  RollingShutterTiming timing;
  timing.readout_s = 0.03;
  LevelCounters counters;
  bool lost = false;
  for (auto _ : state) {
    const RsTrackingResult r =
        tracker.Track(s.ref, s.frame, timing, s.Guess(), Vec6::Zero(), Vec6::Zero(), {}, anchor);
    benchmark::DoNotOptimize(r.tracking.T_kf_f);
    counters.Add(r.tracking);
    lost = lost || r.tracking.lost;
  }
  counters.Report(&state);
  state.counters["lost"] = lost ? 1 : 0;
}

// The rolling-shutter-aware tracker (pose + velocity, 12 parameters) on the same frame with a
// 30 ms readout, from the same pose guess and a zero velocity (the frame is global shutter, so
// the velocity it converges to is ~0; the cost per frame does not depend on the image's
// content). Compare with BM_TrackFrame/affine:0 — the budget is 1.5× of it. Args:
// RsSE3TrackerParams::row_iterations (cold steps), warm_row_iterations (0: no warm start),
// Options::base.allow_avx2.
void BM_TrackFrameAware(benchmark::State& state) {
  RsSE3Tracker::Options o;
  o.rs.row_iterations = static_cast<int>(state.range(0));
  o.rs.warm_row_iterations = static_cast<int>(state.range(1));
  o.base.allow_avx2 = state.range(2) != 0;
  RunAwareTracking(state, RsSE3Tracker(o));
  state.counters["avx2_kernel"] = o.base.allow_avx2 && SE3Tracker::Avx2KernelAvailable() ? 1 : 0;
}
BENCHMARK(BM_TrackFrameAware)
    ->Args({3, 1, 1})
    ->Args({3, 0, 1})
    ->Args({1, 0, 1})
    ->Args({3, 1, 0})
    ->ArgNames({"row_its", "warm_its", "avx2"})
    ->Unit(benchmark::kMillisecond);

// The aware tracker as the system runs it: the motion prior (system/options.h's weights, 1e6) to
// an anchor 0.1 s before the frame (the velocity window), here at the true pose (the frame is
// global shutter: no motion). Arg: Options::base.allow_avx2.
void BM_TrackFrameAwareAnchored(benchmark::State& state) {
  RsSE3Tracker::Options o;
  o.rs.velocity_prior_weight_v = o.rs.velocity_prior_weight_w = 0;
  o.rs.motion_prior_weight_v = o.rs.motion_prior_weight_w = 1e6;
  o.base.allow_avx2 = state.range(0) != 0;
  RsMotionAnchor anchor;
  anchor.T_kf_a = GetScene().T_kf_f;
  anchor.dt_s = 0.1;
  RunAwareTracking(state, RsSE3Tracker(o), anchor);
}
BENCHMARK(BM_TrackFrameAwareAnchored)
    ->Arg(1)
    ->Arg(0)
    ->ArgName("avx2")
    ->Unit(benchmark::kMillisecond);

// One evaluation of the aware tracker per level (compare BM_EvaluateLevel); cold rows
// (Options::row_iterations = 3). Args: level, Options::base.allow_avx2.
void BM_EvaluateLevelAware(benchmark::State& state) {
  const Scene& s = GetScene();
  const int lvl = static_cast<int>(state.range(0));
  RsSE3Tracker::Options o;
  o.base.allow_avx2 = state.range(1) != 0;
  RsSE3Tracker tracker(o);
  RollingShutterTiming timing;
  timing.readout_s = 0.03;
  const RowTimeModel rows = RowTimeModel::From(timing, s.cam);
  Vec6 nu;
  nu << 0.3, 0.0, 0.1, 0.2, 1.0, -0.1;
  const SE3 T_f_kf = s.T_kf_f.Inverse();
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        tracker.Evaluate(s.ref.level(lvl), s.frame.level(lvl), rows, T_f_kf, nu, {}).H);
  }
  state.counters["ns_per_point"] = benchmark::Counter(
      s.ref.level(lvl).num_points,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EvaluateLevelAware)
    ->ArgsProduct({benchmark::CreateDenseRange(0, 4, 1), {1, 0}})
    ->ArgNames({"level", "avx2"})
    ->Unit(benchmark::kMicrosecond);

// Tracking down to level 1 only (LSD-SLAM's default finest level).
void BM_TrackFrameToLevel1(benchmark::State& state) {
  const Scene& s = GetScene();
  SE3Tracker::Options o;
  o.schedule.finest_level = 1;
  SE3Tracker tracker(o);
  for (auto _ : state) benchmark::DoNotOptimize(tracker.Track(s.ref, s.frame, s.Guess()).T_kf_f);
}
BENCHMARK(BM_TrackFrameToLevel1)->Unit(benchmark::kMillisecond);

// One residual + normal-equation evaluation per level (one LM iteration's cost). Args: level,
// Options::allow_avx2.
void BM_EvaluateLevel(benchmark::State& state) {
  const Scene& s = GetScene();
  const int lvl = static_cast<int>(state.range(0));
  SE3Tracker::Options o;
  o.allow_avx2 = state.range(1) != 0;
  SE3Tracker tracker(o);
  const SE3 T_f_kf = s.T_kf_f.Inverse();
  for (auto _ : state) {
    benchmark::DoNotOptimize(tracker.Evaluate(s.ref.level(lvl), s.frame.level(lvl), T_f_kf, {}).H);
  }
  state.counters["points"] = s.ref.level(lvl).num_points;
  state.counters["ns_per_point"] = benchmark::Counter(
      s.ref.level(lvl).num_points,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_EvaluateLevel)
    ->ArgsProduct({benchmark::CreateDenseRange(0, 4, 1), {1, 0}})
    ->ArgNames({"level", "avx2"})
    ->Unit(benchmark::kMicrosecond);

// Preparing a new frame's pyramid (grey + gradients interleaved), part of each tracked frame.
void BM_BuildTrackingFrame(benchmark::State& state) {
  const Scene& s = GetScene();
  size_t bytes = 0;
  for (auto _ : state) {
    const TrackingFrame f = TrackingFrame::Build(s.frame_image, s.cam, 5);
    bytes = f.MemoryBytes();
    benchmark::DoNotOptimize(f.level(0).igg.data());
  }
  state.counters["MiB"] = bytes / (1024.0 * 1024.0);
}
BENCHMARK(BM_BuildTrackingFrame)->Unit(benchmark::kMillisecond);

// Once per keyframe (and after each depth update the tracker should see).
void BM_BuildTrackingReference(benchmark::State& state) {
  const Scene& s = GetScene();
  size_t bytes = 0;
  for (auto _ : state) {
    const TrackingReference r = TrackingReference::Build(s.kf_image, s.depth, s.cam);
    bytes = r.MemoryBytes();
    benchmark::DoNotOptimize(r.level(0).x.data());
  }
  state.counters["MiB"] = bytes / (1024.0 * 1024.0);
  for (int l = 0; l < 5; ++l) {
    state.counters["points_l" + std::to_string(l)] = s.ref.level(l).num_points;
  }
}
BENCHMARK(BM_BuildTrackingReference)->Unit(benchmark::kMillisecond);

const DepthPyramid& Sim3CurrentDepth() {
  const Scene& s = GetScene();
  static const DepthPyramid* cur_depth = [&] {
    const testing::TestRoom::View v = s.room.Render(s.cam, s.T_w_kf * s.T_kf_f, 1);
    return new DepthPyramid(
        DepthPyramid::Build(testing::SemiDenseDepth(v.image, v.depth, 6.0f), 5));
  }();
  return *cur_depth;
}

// Keyframe-to-keyframe Sim(3) alignment (per new keyframe / loop candidate, not per frame).
// Arg: Sim3Tracker::Options::allow_avx2 (the AVX2 kernel runs only where the CPU has it).
void BM_Sim3Track(benchmark::State& state) {
  const Scene& s = GetScene();
  const DepthPyramid& cur_depth = Sim3CurrentDepth();
  Sim3Tracker::Options o;
  o.allow_avx2 = state.range(0) != 0;
  Sim3Tracker tracker(o);
  int iterations = 0;
  double err_mm = 0, scale = 0;
  for (auto _ : state) {
    const Sim3TrackingResult r = tracker.Track(s.ref, s.frame, cur_depth, Sim3(s.Guess()));
    benchmark::DoNotOptimize(r.S_ref_cur);
    iterations = 0;
    for (const Sim3TrackingLevelStats& l : r.levels) iterations += l.iterations;
    err_mm = 1e3 * (r.S_ref_cur.translation() - s.T_kf_f.translation()).norm();
    scale = r.S_ref_cur.scale();
  }
  state.counters["lm_steps"] = iterations;
  state.counters["err_mm"] = err_mm;
  state.counters["scale"] = scale;
  state.counters["avx2_kernel"] = o.allow_avx2 && SE3Tracker::Avx2KernelAvailable() ? 1 : 0;
}
BENCHMARK(BM_Sim3Track)->Arg(1)->Arg(0)->ArgName("avx2")->Unit(benchmark::kMillisecond);

// One Sim(3) normal-equation evaluation at level 1 (the finest the constraints use). Arg:
// allow_avx2.
void BM_Sim3EvaluateLevel1(benchmark::State& state) {
  const Scene& s = GetScene();
  const DepthPyramid& cur_depth = Sim3CurrentDepth();
  Sim3Tracker::Options o;
  o.allow_avx2 = state.range(0) != 0;
  Sim3Tracker tracker(o);
  const AlignedFloats samples = Sim3Tracker::DepthSamples(cur_depth.levels[1]);
  const Sim3 S_cur_ref(s.T_kf_f.Inverse());
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        tracker.Evaluate(s.ref.level(1), s.frame.level(1), samples, S_cur_ref).H);
  }
  state.counters["ns_per_point"] =
      benchmark::Counter(s.ref.level(1).num_points, benchmark::Counter::kIsIterationInvariantRate |
                                                        benchmark::Counter::kInvert);
}
BENCHMARK(BM_Sim3EvaluateLevel1)->Arg(1)->Arg(0)->ArgName("avx2")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rsslam

BENCHMARK_MAIN();
