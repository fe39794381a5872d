// Cost of undistortion on a EuRoC-sized (752 × 480) radial-tangential camera: building the remap
// table (once per camera), applying it (once per frame), and the Newton unprojection.
#include <benchmark/benchmark.h>

#include "rsslam/camera/example_calibrations.h"
#include "rsslam/camera/undistorter.h"

namespace rsslam {
namespace {

std::shared_ptr<const CameraModel> Euroc() { return MakeCameraModel(EurocCam0Spec()); }

void BM_UndistortApply(benchmark::State& state) {
  const auto cam = Euroc();
  UndistortOutput crop;
  crop.mode = UndistortOutput::Mode::kCrop;
  const Undistorter und(cam, ComputeOutputCamera(*cam, crop).value());
  ImageF in(752, 480);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 752; ++x) in(x, y) = static_cast<float>((x * 7 + y * 13) % 255);
  ImageF out;
  for (auto _ : state) {
    und.Undistort(in, &out);
    benchmark::DoNotOptimize(out.row(0));
  }
  state.SetItemsProcessed(state.iterations() * 752 * 480);
}
BENCHMARK(BM_UndistortApply);

void BM_UndistortBuildTable(benchmark::State& state) {
  const auto cam = Euroc();
  UndistortOutput crop;
  crop.mode = UndistortOutput::Mode::kCrop;
  const PinholeCamera out = ComputeOutputCamera(*cam, crop).value();
  for (auto _ : state) {
    Undistorter und(cam, out);
    benchmark::DoNotOptimize(und.valid_fraction());
  }
}
BENCHMARK(BM_UndistortBuildTable)->Unit(benchmark::kMillisecond);

void BM_ComputeCropCamera(benchmark::State& state) {
  const auto cam = Euroc();
  UndistortOutput crop;
  crop.mode = UndistortOutput::Mode::kCrop;
  for (auto _ : state) benchmark::DoNotOptimize(ComputeOutputCamera(*cam, crop));
}
BENCHMARK(BM_ComputeCropCamera)->Unit(benchmark::kMillisecond);

void BM_RadTanUnproject(benchmark::State& state) {
  const auto cam = Euroc();
  double x = 0;
  for (auto _ : state) {
    x = x > 750 ? 0 : x + 1.37;
    benchmark::DoNotOptimize(cam->Unproject(Vec2(x, 0.3 * x)));
  }
}
BENCHMARK(BM_RadTanUnproject);

}  // namespace
}  // namespace rsslam

BENCHMARK_MAIN();
