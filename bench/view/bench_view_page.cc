// How fluid the report stays with a large map: writes a synthetic run of N points (a room-sized
// cloud around a circular path), makes its report with `rsslam view`'s writer, opens it in
// headless Chromium and prints the time to the first drawn frame and the time per frame with
// every embedded point and with the point count drawn while the view is dragged.
//   bench_view_page [points=1000000] [max_points=1000000] [work_dir=bench_view_page.tmp]
// Headless Chromium renders WebGL on the CPU (SwiftShader): compare the two per-frame times with
// each other, not with a GPU.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "rsslam/io/ply.h"
#include "rsslam/io/trajectory_io.h"
#include "view/headless_chromium.h"
#include "view_report.h"

namespace fs = std::filesystem;
using rsslam::testing::HeadlessChromium;

namespace {

void WriteSyntheticRun(const fs::path& dir, int64_t points) {
  fs::create_directories(dir);
  rsslam::Trajectory traj;
  std::ofstream frames(dir / "frames.csv");
  frames << "index,t_s,state,keyframe_id,new_keyframe,good_fraction\n";
  for (int i = 0; i < 300; ++i) {
    const double a = 2 * M_PI * i / 300;
    traj.push_back({i / 30.0, rsslam::SE3(rsslam::SO3::Exp(rsslam::Vec3(0, a, 0)),
                                          rsslam::Vec3(std::cos(a), 0, std::sin(a)))});
    frames << i << ',' << i / 30.0 << ",tracked," << i / 30 << ',' << (i % 30 == 0) << ",0.95\n";
  }
  rsslam::WriteTumTrajectory((dir / "trajectory.txt").string(), traj);
  rsslam::Trajectory kfs;
  for (int i = 0; i < 300; i += 30) kfs.push_back(traj[i]);
  rsslam::WriteTumTrajectory((dir / "keyframes.txt").string(), kfs);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-4, 4), g(0, 255);
  std::vector<rsslam::PlyPoint> cloud(points);
  for (int64_t i = 0; i < points; ++i) {
    cloud[i] = {u(rng), 0.5f * u(rng), u(rng), g(rng), static_cast<int32_t>(i * 10 / points)};
  }
  rsslam::WritePly((dir / "pointcloud.ply").string(), cloud);
}

}  // namespace

int main(int argc, char** argv) {
  const int64_t points = argc > 1 ? std::atoll(argv[1]) : 1000000;
  const int64_t max_points = argc > 2 ? std::atoll(argv[2]) : 1000000;
  const fs::path work = argc > 3 ? argv[3] : "bench_view_page.tmp";
  const std::string browser = HeadlessChromium::Find();
  if (browser.empty()) {
    std::fprintf(stderr, "bench_view_page: no Chromium found (install Debian's chromium)\n");
    return 1;
  }
  fs::remove_all(work);
  WriteSyntheticRun(work / "run", points);
  rsslam::app::ViewReportRequest request;
  request.runs.push_back({(work / "run").string(), "synthetic"});
  request.out_dir = (work / "report").string();
  request.max_points = max_points;
  const std::string index = rsslam::app::WriteViewReport(request);
  std::printf("data.js: %.1f MB for %lld of %lld points\n",
              fs::file_size(work / "report" / "data.js") / 1e6,
              static_cast<long long>(std::min(points, max_points)), static_cast<long long>(points));

  HeadlessChromium b(browser, (work / "profile").string(), 1280, 900);
  const auto t0 = std::chrono::steady_clock::now();
  b.Navigate("file://" + fs::absolute(index).string());
  if (!b.WaitFor("window.rsslamView && rsslamView.ready", std::chrono::milliseconds(120000))) {
    std::fprintf(stderr, "bench_view_page: the page did not get ready\n");
    return 1;
  }
  const double load_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Per-frame time: render and wait for the pixels (readPixels ends the frame's work).
  const nlohmann::json ms = b.Evaluate(R"((() => {
    const s = rsslamView.scene, gl = s.renderer.getContext(), px = new Uint8Array(4);
    const time = n => { s.render(); const t0 = performance.now();
      for (let i = 0; i < n; ++i) { s.render(); gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px); }
      return (performance.now() - t0) / n; };
    s.dragging = false; s.applyBudget(); const full = time(5);
    s.dragging = true; s.applyBudget(); const lod = time(5);
    s.dragging = false; s.applyBudget();
    return [full, lod, rsslamView.stats().runs[0].points_embedded];
  })())");
  std::printf("load to first frame: %.2f s\n", load_s);
  std::printf("per frame, %lld points: %.1f ms\n", ms[2].get<long long>(), ms[0].get<double>());
  std::printf("per frame while dragging (at most 150000 points): %.1f ms\n", ms[1].get<double>());
  return b.errors().empty() ? 0 : 1;
}
