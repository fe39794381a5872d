// Depth estimation speed on a 640×480 keyframe of the simulator's slow preset, and keyframe memory.
//   build/bench/depth/bench_depth --benchmark_min_time=0.5
// "Steady" = the keyframe already mapped from 10 frames (searches over the prior's ±2σ);
// "FirstFrame" = an empty map (every candidate searches the whole inverse-depth range).
// "Rows" = the same frame rendered as a rolling-shutter frame (t_r = 30 ms, 45 °/s and 0.3 m/s),
// searched in the row of each match (row_stereo.h).
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "rsslam/testing/depth_util.h"
#include "rsslam/depth/depth_update.h"
#include "rsslam/depth/propagate.h"
#include "rsslam/depth/regularize.h"
#include "rsslam/depth/row_stereo.h"
#include "rsslam/geometry/so3.h"

namespace rsslam::depth {
namespace {

struct Data {
  testing::TestSequence seq{640, 480};
  Keyframe empty, mapped;
  Frame next;
  SE3 T_next_kf;
  ImageF next_rs;  // view 11 with rows exposed over a 30 ms readout
  RowMotion next_rs_motion;
  Data() {
    // As the system makes keyframes: the pyramid, no gradient images.
    const Frame f0 = seq.View(0).frame;
    empty.frame = Frame::Build(0, 0.0, f0.image(0), f0.camera, f0.num_levels(), false);
    empty.depth.Reset(640, 480);
    mapped = empty;
    for (int k = 1; k <= 10; ++k) UpdateDepth(seq.View(k).frame, seq.T_b_a(k, 0), {}, &mapped);
    next = seq.View(11).frame;
    T_next_kf = seq.T_b_a(11, 0);
    const Vec3 v_m(0.3, 0.0, 0.05), w(0.1, 0.8, 0.05);
    next_rs_motion.timing.readout_s = 0.03;
    next_rs_motion.T_kf_f = T_next_kf.Inverse();
    next_rs_motion.velocity << v_m / seq.unit_m(), w;
    std::vector<SE3> rows;
    for (int r = 0; r < 480; ++r) {
      const double tau = next_rs_motion.timing.RowTime(0.0, r, 480);
      rows.push_back(seq.T_w_c(11) * SE3(SO3::Exp(tau * w), tau * v_m));
    }
    next_rs = seq.RenderRows(rows);
  }
};

const Data& GetData() {
  static const std::unique_ptr<Data> data = std::make_unique<Data>();
  return *data;
}

void Observe(benchmark::State& state, bool steady, bool rows = false) {
  const Data& d = GetData();
  DepthOptions o;
  o.num_threads = static_cast<int>(state.range(0));
  UpdateStats st;
  for (auto _ : state) {
    state.PauseTiming();
    Keyframe kf = steady ? d.mapped : d.empty;
    state.ResumeTiming();
    st = rows ? ObserveDepthRows(d.next_rs, d.next_rs_motion, o, &kf)
              : ObserveDepth(d.next, d.T_next_kf, o, &kf);
    benchmark::DoNotOptimize(kf.depth.idepth.data());
  }
  state.counters["candidates"] = st.candidates;
  state.counters["fused"] = st.fused;
  state.counters["created"] = st.created;
  state.counters["row_researches"] = st.row_researches;
}

void BM_ObserveDepthSteady(benchmark::State& state) { Observe(state, true); }
void BM_ObserveDepthFirstFrame(benchmark::State& state) { Observe(state, false); }
BENCHMARK(BM_ObserveDepthSteady)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ObserveDepthFirstFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
void BM_ObserveDepthRowsSteady(benchmark::State& state) { Observe(state, true, true); }
void BM_ObserveDepthRowsFirstFrame(benchmark::State& state) { Observe(state, false, true); }
BENCHMARK(BM_ObserveDepthRowsSteady)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ObserveDepthRowsFirstFrame)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FillHolesAndRegularize(benchmark::State& state) {
  const Data& d = GetData();
  const DepthOptions o;
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    Keyframe kf = d.mapped;
    state.ResumeTiming();
    FillHoles(kf.frame, o.regularize, o.stereo.min_gradient, o.fusion.blacklist_min, threads,
              &kf.depth);
    Regularize(o.regularize, false, threads, &kf.depth);
    benchmark::DoNotOptimize(kf.depth.idepth_smoothed.data());
  }
}
BENCHMARK(BM_FillHolesAndRegularize)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MakeKeyframeDepth(benchmark::State& state) {
  const Data& d = GetData();
  const DepthOptions o;
  for (auto _ : state) {
    state.PauseTiming();
    Keyframe next;
    next.frame = d.next;
    state.ResumeTiming();
    benchmark::DoNotOptimize(MakeKeyframeDepth(d.mapped, d.T_next_kf, o, &next));
  }
}
BENCHMARK(BM_MakeKeyframeDepth)->Unit(benchmark::kMillisecond)->UseRealTime();

// Every buffer a mapped 640×480 keyframe holds (Keyframe::MemoryBytes: the image pyramid, any
// gradient images, the depth map's per-pixel arrays); target < 8 MB.
void BM_KeyframeMemory(benchmark::State& state) {
  const Data& d = GetData();
  Keyframe kf = d.mapped;
  for (auto _ : state) benchmark::DoNotOptimize(kf.MemoryBytes());
  state.counters["keyframe_MB"] = kf.MemoryBytes() / 1e6;
  state.counters["depth_map_MB"] = kf.depth.MemoryBytes() / 1e6;
  state.counters["images_MB"] = kf.frame.MemoryBytes() / 1e6;
  // A tracked frame (what a keyframe held before: the pyramid with its gradient images).
  state.counters["tracked_frame_MB"] = d.next.MemoryBytes() / 1e6;
}
BENCHMARK(BM_KeyframeMemory)->Iterations(1);

}  // namespace
}  // namespace rsslam::depth

BENCHMARK_MAIN();
