// Cost of one trajectory comparison at KITTI / TUM sizes: association (or PCHIP resampling),
// Horn alignment, ATE, Hedborg and RPE together.
#include <benchmark/benchmark.h>

#include <cmath>

#include "rsslam/eval/evaluate.h"

namespace rsslam::eval {
namespace {

TrajectoryInput Make(int n, double dt, double t0) {
  TrajectoryInput in;
  in.name = "bench";
  for (int i = 0; i < n; ++i) {
    const double t = t0 + i * dt;
    in.poses.push_back({t, SE3(SO3::Exp(Vec3(0.1 * std::sin(t), 0.2, 0.3 * t)),
                               Vec3(std::cos(0.1 * t), std::sin(0.1 * t), 0.01 * t))});
    in.frame_index.push_back(i);
  }
  return in;
}

void BM_Evaluate(benchmark::State& state, ResampleKind resample) {
  const int n = static_cast<int>(state.range(0));
  const TrajectoryInput ref = Make(3 * n, 0.01, 0.0), est = Make(n, 0.03, 0.002);
  EvalOptions o;
  o.resample = resample;
  for (auto _ : state) benchmark::DoNotOptimize(Evaluate(ref, est, o).ate_m.rmse);
  state.SetItemsProcessed(state.iterations() * n);
}

BENCHMARK_CAPTURE(BM_Evaluate, associate, ResampleKind::kNone)->Arg(800)->Arg(4541);
BENCHMARK_CAPTURE(BM_Evaluate, pchip, ResampleKind::kPchip)->Arg(800)->Arg(4541);

}  // namespace
}  // namespace rsslam::eval

BENCHMARK_MAIN();
