// The report of `rsslam view` in a real browser: Debian's headless Chromium (SwiftShader WebGL)
// opens index.html from the file system and the test checks from inside the page that the 3D
// view drew, that the counts it shows are the run's files', that the replay slider moves the
// replayed camera to the run's aligned poses, and that the console stayed free of errors.
// Screenshots are kept in <build>/test_artifacts/view/. Skipped, with the reason, where no
// Chromium is installed (scripts/install-deps.sh installs it).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "rsslam/eval/evaluate.h"
#include "rsslam/io/ply.h"
#include "rsslam/io/trajectory_io.h"
#include "support/cli.h"
#include "support/test_paths.h"
#include "view/headless_chromium.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;
using testing::HeadlessChromium;
using testing::RunCli;

#define REQUIRE_CHROMIUM()                                                                  \
  do {                                                                                      \
    if (HeadlessChromium::Find().empty()) {                                                 \
      GTEST_SKIP() << "no Chromium found (install Debian's chromium, as "                   \
                      "scripts/install-deps.sh does, or set RSSLAM_CHROMIUM to a browser)"; \
    }                                                                                       \
  } while (0)

fs::path ArtefactDir() {
  const fs::path dir = fs::path(RSSLAM_TEST_TMP).parent_path() / "test_artifacts" / "view";
  fs::create_directories(dir);
  return dir;
}

// 40 frames of the slow hand-held motion at 320x240: a map, a path and a rolling shutter.
fs::path Simulate(const fs::path& dir) {
  const testing::CliResult r = RunCli(
      "simulate --preset slow --frames 40 --width 320 --height 240 --fx 250 --seed 3 --quiet "
      "--out '" +
      (dir / "seq").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.all();
  return dir / "seq";
}

void RunSlam(const fs::path& dataset, const fs::path& out, const std::string& extra) {
  const testing::CliResult r = RunCli("run --dataset '" + dataset.string() + "' --out '" +
                                      out.string() + "' --quiet " + extra);
  ASSERT_EQ(r.exit_code, 0) << r.all();
}

struct Page {
  std::unique_ptr<HeadlessChromium> browser;
  nlohmann::json stats;
};

// Opens the report and waits until the page says it has drawn.
Page Open(const fs::path& index, const std::string& profile) {
  Page p;
  p.browser = std::make_unique<HeadlessChromium>(HeadlessChromium::Find(),
                                                 testing::ScratchDir(profile).string(), 1280, 900);
  p.browser->Navigate("file://" + fs::absolute(index).string());
  EXPECT_TRUE(p.browser->WaitFor("window.rsslamView && rsslamView.ready", milliseconds(30000)))
      << "page errors: " << p.browser->Evaluate("JSON.stringify(window.rsslamErrors)").dump();
  p.stats = nlohmann::json::parse(
      p.browser->Evaluate("JSON.stringify(rsslamView.stats())").get<std::string>());
  return p;
}

// After a change of the page: two animation frames, so the on-demand render has happened.
void Settle(HeadlessChromium& b) {
  b.Evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(() => r(1))))");
}

std::string JoinErrors(const HeadlessChromium& b) {
  std::string s;
  for (const std::string& e : b.errors()) s += "\n  " + e;
  return s;
}

void ExpectNoErrors(HeadlessChromium& b) {
  EXPECT_TRUE(b.errors().empty()) << "console / page errors:" << JoinErrors(b);
  EXPECT_EQ(b.Evaluate("window.rsslamErrors.length"), 0)
      << b.Evaluate("JSON.stringify(window.rsslamErrors)").dump();
}

// The canvas area of a screenshot (saved as an artefact).
cv::Mat CanvasOf(HeadlessChromium& b, const std::string& artefact) {
  const std::string png = b.ScreenshotPng();
  std::ofstream(ArtefactDir() / artefact, std::ios::binary) << png;
  const cv::Mat shot = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_COLOR);
  const nlohmann::json r = b.Evaluate(
      "(() => { const r = document.getElementById('scene').getBoundingClientRect(); "
      "return [r.left, r.top, r.width, r.height]; })()");
  const cv::Rect rect(static_cast<int>(r[0].get<double>()), static_cast<int>(r[1].get<double>()),
                      static_cast<int>(r[2].get<double>()), static_cast<int>(r[3].get<double>()));
  EXPECT_GT(rect.area(), 100 * 100);
  return shot(rect & cv::Rect(0, 0, shot.cols, shot.rows)).clone();
}

// Pixels that differ from the canvas background (#15191c) by more than a few grey levels.
double DrawnFraction(const cv::Mat& canvas) {
  int drawn = 0;
  for (int y = 0; y < canvas.rows; ++y) {
    for (int x = 0; x < canvas.cols; ++x) {
      const cv::Vec3b p = canvas.at<cv::Vec3b>(y, x);  // BGR
      drawn += std::abs(p[0] - 0x1c) + std::abs(p[1] - 0x19) + std::abs(p[2] - 0x15) > 12;
    }
  }
  return static_cast<double>(drawn) / (canvas.rows * canvas.cols);
}

int DifferentPixels(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  cv::Mat grey;
  cv::transform(d, grey, cv::Matx13f(1, 1, 1));
  return cv::countNonZero(grey > 30);
}

size_t CsvRows(const fs::path& path, const std::string& needle = "") {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  size_t n = 0;
  while (std::getline(in, line)) n += needle.empty() || line.find(needle) != std::string::npos;
  return n;
}

// Moves the replay slider as a user does (value + input event); returns the replayed camera.
nlohmann::json SlideTo(HeadlessChromium& b, const std::string& where) {
  return b.Evaluate("(() => { const s = document.getElementById('time'); s.value = " + where +
                    "; s.dispatchEvent(new Event('input')); return rsslamView.currentCamera(0); "
                    "})()");
}

// Bad input: one line naming the file, exit 2, and nothing claimed as written.
TEST(ViewCli, NotARunFolderOrAMissingGroundTruthFailsWithOneLine) {
  const fs::path dir = testing::ScratchDir("view_cli_bad");
  testing::CliResult r = RunCli("view '" + dir.string() + "' --out '" + (dir / "r").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "rsslam: error: " + (dir / "trajectory.txt").string() +
                       ": missing: not a run folder of rsslam run?\n");
  std::ofstream(dir / "trajectory.txt") << "0 0 0 0 0 0 0 1\n";
  r = RunCli("view '" + dir.string() + "' --gt '" + (dir / "none.txt").string() + "' --out '" +
             (dir / "r").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find((dir / "none.txt").string()), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(ViewBrowser, RunWithViewDrawsTheMapShowsTheFilesCountsAndTheSliderMovesTheCamera) {
  REQUIRE_CHROMIUM();
  const fs::path dir = testing::ScratchDir("view_browser_run");
  const fs::path seq = Simulate(dir);
  const fs::path out = dir / "run";
  RunSlam(seq / "rs", out, "--rolling-shutter rectify --view");
  ASSERT_TRUE(fs::exists(out / "report" / "index.html"));
  Page page = Open(out / "report" / "index.html", "view_browser_run_profile");
  HeadlessChromium& b = *page.browser;

  const size_t points = ReadPly((out / "pointcloud.ply").string()).points.size();
  const Trajectory est = ReadTumTrajectory((out / "trajectory.txt").string()).poses;
  const Trajectory gt = ReadTumTrajectory((seq / "rs" / "groundtruth.txt").string()).poses;
  ASSERT_GT(points, 1000u);
  ASSERT_EQ(page.stats["runs"].size(), 1u);
  const nlohmann::json& run = page.stats["runs"][0];
  EXPECT_EQ(run["points_in_file"], points);
  EXPECT_EQ(run["points_drawn"], points);  // fewer than the budget: every point is drawn
  EXPECT_EQ(page.stats["last_render"]["points"], points);  // and the renderer drew them
  EXPECT_EQ(run["trajectory_vertices"], est.size());
  EXPECT_EQ(run["keyframe_frusta"],
            ReadTumTrajectory((out / "keyframes.txt").string()).poses.size());
  EXPECT_EQ(run["frames"], CsvRows(out / "frames.csv"));
  EXPECT_EQ(run["lost"], CsvRows(out / "frames.csv", ",lost,"));
  EXPECT_EQ(page.stats["gt_vertices"], gt.size());  // the dataset's own ground truth
  EXPECT_EQ(page.stats["trajectories_shown"], 2);

  // The 3D view drew: the map fills a good part of the canvas, in many grey levels.
  const cv::Mat last = CanvasOf(b, "run_view_last_frame.png");
  EXPECT_GT(DrawnFraction(last), 0.05);
  cv::Scalar mean, stddev;
  cv::meanStdDev(last, mean, stddev);
  EXPECT_GT(stddev[0], 10.0);

  // The slider moves the replayed camera to the run's poses after eval's Sim(3) alignment.
  eval::TrajectoryInput gt_in{"gt", gt, {}, true}, est_in{"est", est, {}, true};
  for (size_t i = 0; i < gt.size(); ++i) gt_in.frame_index.push_back(static_cast<long long>(i));
  for (size_t i = 0; i < est.size(); ++i) est_in.frame_index.push_back(static_cast<long long>(i));
  const Sim3 S = eval::Evaluate(gt_in, est_in, eval::EvalOptions()).S_ref_est;
  const nlohmann::json at_end = SlideTo(b, "s.max");
  const nlohmann::json at_start = SlideTo(b, "0");
  Settle(b);
  for (const auto& [cam, pose] :
       {std::pair{at_start, est.front()}, std::pair{at_end, est.back()}}) {
    ASSERT_TRUE(cam.is_array()) << cam.dump();
    const Vec3 want = S * pose.T_w_c.translation();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(cam[k].get<double>(), want[k], 1e-4) << cam.dump();
  }
  const Vec3 moved(at_end[0].get<double>() - at_start[0].get<double>(),
                   at_end[1].get<double>() - at_start[1].get<double>(),
                   at_end[2].get<double>() - at_start[2].get<double>());
  EXPECT_GT(moved.norm(), 0.02);
  EXPECT_NE(b.Evaluate("document.getElementById('frame-info').textContent")
                .get<std::string>()
                .find("frame 1 / " + std::to_string(CsvRows(out / "frames.csv"))),
            std::string::npos);
  const cv::Mat first = CanvasOf(b, "run_view_first_frame.png");
  EXPECT_GT(DifferentPixels(first, last), 50);  // the replayed camera moved on screen
  // The rolling-shutter frame pair is there and loaded.
  EXPECT_EQ(b.Evaluate("Array.from(document.querySelectorAll('#images img'))"
                       ".filter(i => i.complete && i.naturalWidth > 0).length"),
            2);
  ExpectNoErrors(b);
}

TEST(ViewBrowser, TwoRunsAndAGroundTruthShowThreeTrajectoriesAndEvalsErrors) {
  REQUIRE_CHROMIUM();
  const fs::path dir = testing::ScratchDir("view_browser_two");
  const fs::path seq = Simulate(dir);
  RunSlam(seq / "rs", dir / "rectify", "--rolling-shutter rectify");
  RunSlam(seq / "rs", dir / "off", "");
  const std::string gt = (seq / "rs" / "groundtruth.txt").string();
  const testing::CliResult v =
      RunCli("view '" + (dir / "rectify").string() + "' '" + (dir / "off").string() + "' --gt '" +
             gt + "' --out '" + (dir / "report").string() + "'");
  ASSERT_EQ(v.exit_code, 0) << v.all();
  const testing::CliResult e =
      RunCli("eval --gt '" + gt + "' --est '" + (dir / "rectify" / "trajectory.txt").string() +
             "' '" + (dir / "off" / "trajectory.txt").string() + "' --json '" +
             (dir / "eval.json").string() + "'");
  ASSERT_EQ(e.exit_code, 0) << e.all();
  const nlohmann::json ev = testing::ReadJson(dir / "eval.json");

  Page page = Open(dir / "report" / "index.html", "view_browser_two_profile");
  HeadlessChromium& b = *page.browser;
  EXPECT_EQ(page.stats["trajectories_shown"], 3);
  EXPECT_EQ(page.stats["gt_vertices"], ReadTumTrajectory(gt).poses.size());
  ASSERT_EQ(page.stats["runs"].size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const fs::path run = dir / (i == 0 ? "rectify" : "off");
    EXPECT_EQ(page.stats["runs"][i]["trajectory_vertices"],
              ReadTumTrajectory((run / "trajectory.txt").string()).poses.size());
  }
  // The page's eval table shows eval's numbers (ATE rmse, 4 decimals).
  const nlohmann::json rows = b.Evaluate(
      "Array.from(document.querySelectorAll('#eval-table tbody tr'))"
      ".map(tr => Array.from(tr.children).map(td => td.textContent))");
  ASSERT_EQ(rows.size(), 2u) << rows.dump();
  for (int i = 0; i < 2; ++i) {
    char want[32];
    std::snprintf(want, sizeof(want), "%.4f",
                  ev["results"][i]["ate_translation_m"]["rmse"].get<double>());
    EXPECT_EQ(rows[i][4], want) << rows.dump();
    EXPECT_EQ(rows[i][3], ev["results"][i]["pairs"].dump());
  }
  // One error curve per run.
  EXPECT_EQ(b.Evaluate("document.querySelectorAll('#plot-error polyline').length"), 2);
  const cv::Mat shot = CanvasOf(b, "two_runs_and_gt.png");
  EXPECT_GT(DrawnFraction(shot), 0.05);
  // Keyframe colours and a larger point size change what is drawn.
  b.Evaluate(
      "(() => { const c = document.getElementById('point-colour'); c.value = 'keyframe'; "
      "c.dispatchEvent(new Event('change')); })()");
  Settle(b);
  const cv::Mat coloured = CanvasOf(b, "two_runs_keyframe_colours.png");
  EXPECT_GT(DifferentPixels(shot, coloured), 1000);
  b.Evaluate(
      "(() => { const s = document.getElementById('point-size'); s.value = 6; "
      "s.dispatchEvent(new Event('input')); })()");
  Settle(b);
  EXPECT_GT(DrawnFraction(CanvasOf(b, "two_runs_large_points.png")), DrawnFraction(coloured));
  // The ground truth's toggle hides it.
  b.Evaluate(
      "(() => { const c = Array.from(document.querySelectorAll('#layers input')).pop(); "
      "c.checked = false; c.dispatchEvent(new Event('change')); })()");
  EXPECT_EQ(b.Evaluate("rsslamView.stats().trajectories_shown"), 2);
  ExpectNoErrors(b);
}

TEST(ViewBrowser, DemoReportShowsItsRunsTableAndFrames) {
  REQUIRE_CHROMIUM();
  const fs::path dir = testing::ScratchDir("view_browser_demo");
  const testing::CliResult d =
      RunCli("demo --out '" + dir.string() +
             "' --frames 30 --successes 1 --max-runs 1 --setups RS/off,RS/rectify --jobs 2");
  ASSERT_EQ(d.exit_code, 0) << d.all();
  Page page = Open(dir / "report" / "index.html", "view_browser_demo_profile");
  HeadlessChromium& b = *page.browser;
  ASSERT_EQ(page.stats["runs"].size(), 2u);
  EXPECT_EQ(page.stats["runs"][0]["name"], "RS/off");
  EXPECT_EQ(page.stats["runs"][1]["name"], "RS/rectify");
  EXPECT_EQ(page.stats["trajectories_shown"], 3);
  const nlohmann::json table = b.Evaluate(
      "Array.from(document.querySelectorAll('#extra-tables tbody tr')).map(tr => "
      "tr.children[0].textContent)");
  EXPECT_EQ(table, nlohmann::json({"RS/off", "RS/rectify"}));
  // The demo's example frame and each rolling-shutter run's raw / rectified pair, loaded.
  EXPECT_EQ(b.Evaluate("Array.from(document.querySelectorAll('#images img'))"
                       ".filter(i => i.complete && i.naturalWidth > 0).length"),
            5);
  EXPECT_GT(DrawnFraction(CanvasOf(b, "demo.png")), 0.05);
  ExpectNoErrors(b);
}

TEST(ViewBrowser, StabilityReportShowsEveryCountedRun) {
  REQUIRE_CHROMIUM();
  const fs::path dir = testing::ScratchDir("view_browser_stability");
  const fs::path seq = Simulate(dir);
  const testing::CliResult s =
      RunCli("stability --dataset '" + (seq / "rs").string() + "' --gt '" +
             (seq / "rs" / "groundtruth.txt").string() +
             "' --successes 2 --max-runs 2 --jobs 2 --out '" + (dir / "st").string() + "'");
  ASSERT_EQ(s.exit_code, 0) << s.all();
  Page page = Open(dir / "st" / "report" / "index.html", "view_browser_stability_profile");
  HeadlessChromium& b = *page.browser;
  ASSERT_EQ(page.stats["runs"].size(), 2u);
  EXPECT_EQ(page.stats["runs"][1]["name"], "seed 1");
  EXPECT_EQ(page.stats["trajectories_shown"], 3);
  EXPECT_EQ(b.Evaluate("document.querySelectorAll('#extra-tables tbody tr').length"), 2);
  ExpectNoErrors(b);
}

}  // namespace
}  // namespace rsslam
