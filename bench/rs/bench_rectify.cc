// Cost of rolling-shutter rectification of one 640×480 frame (target: ≤ 2 ms on one core).
//   ./build/bench/rs/bench_rectify
#include <benchmark/benchmark.h>

#include <cmath>
#include <utility>

#include "rsslam/rs/depth_grid.h"
#include "rsslam/rs/rectifier.h"

namespace rsslam::rs {
namespace {

void BM_RectifyVga(benchmark::State& state) {
  const PinholeCamera cam = PinholeCamera::Centred(640, 480, 500);
  RollingShutterTiming timing;
  timing.readout_s = 0.03;
  Vec6 xi;
  xi << 0.8, 0.1, 0.2, 0.5, 2.0, -0.3;
  const IntraFrameMotion motion(0.0, SE3(), 0.1, SE3::Exp(0.1 * xi));
  RectifierOptions options;
  options.model = state.range(0) ? RectifyModel::kRotationTranslation : RectifyModel::kRotation;
  // Per-pixel depth (2): a semi-dense keyframe map (every third pixel, depth 1–4) moved into the
  // frame, as the system builds it for every rectification.
  DepthMap kf_depth;
  kf_depth.Reset(640, 480);
  for (int y = 0; y < 480; ++y)
    for (int x = y % 3; x < 640; x += 3) {
      const int i = kf_depth.index(x, y);
      kf_depth.valid[i] = 1;
      kf_depth.idepth[i] = kf_depth.idepth_smoothed[i] =
          static_cast<float>(1.0 / (2.5 + 1.5 * std::sin(0.01 * x + 0.02 * y)));
    }
  const SE3 T_f_kf = SE3::Exp(0.05 * xi);
  ImageF img(640, 480);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) img(x, y) = 128 + 100 * std::sin(0.1 * x) * std::cos(0.07 * y);
  ImageF out;
  std::vector<uint8_t> valid;
  for (auto _ : state) {
    InverseDepthGrid grid;
    if (state.range(0) == 2) {
      grid = WarpKeyframeDepthToGrid(kf_depth, cam, T_f_kf, options.grid_step_px, {});
    }
    const RowWarp warp(cam, timing, motion, 0.1, options, std::move(grid));  // setup included
    RectifyImage(img, warp, &out, &valid);
    benchmark::DoNotOptimize(out.row(240)[320]);
  }
  state.SetLabel(state.range(0) == 2   ? "per-pixel depth (keyframe map, 1/3 of pixels)"
                 : state.range(0) == 1 ? "rotation+translation (eq. 3.5)"
                                       : "rotation (eq. 3.2)");
}
BENCHMARK(BM_RectifyVga)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rsslam::rs

BENCHMARK_MAIN();
