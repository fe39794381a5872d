// The system end to end through the CLI on simulated sequences with exact ground truth.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "rsslam/io/trajectory_io.h"
#include "support/cli.h"
#include "support/test_paths.h"
#include "support/trajectory_eval.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;

using testing::AteByTime;
using testing::CliResult;
using testing::PathLengthM;
using testing::ReadJson;
using testing::RunCli;

struct RunMetrics {
  double ate_rmse_m = 0, path_m = 0;
  int64_t lost = 0, frames = 0, reinitialisations = 0;
  std::string traj_bytes;
};

RunMetrics RunAndEvaluate(const fs::path& seq, const fs::path& out, const std::string& extra) {
  const CliResult run =
      RunCli("run --dataset " + seq.string() + " --out " + out.string() + " --quiet " + extra);
  EXPECT_EQ(run.exit_code, 0) << run.all();
  RunMetrics m;
  const auto summary = ReadJson(out / "summary.json");
  m.lost = summary["lost"];
  m.frames = summary["frames"];
  m.reinitialisations = summary["reinitialisations"];
  const auto gt = ReadTumTrajectory((seq / "groundtruth.txt").string());
  const auto est = ReadTumTrajectory((out / "trajectory.txt").string());
  const eval::EvalResult r = AteByTime(gt.poses, est.poses);
  m.ate_rmse_m = r.ate_m.rmse;
  m.path_m = PathLengthM(gt.poses);
  m.traj_bytes = testing::ReadText(out / "trajectory.txt");
  return m;
}

// ctest runs every TEST in its own process, possibly in parallel: each test simulates into a
// scratch folder of its own.
fs::path Simulate(const std::string& name, int frames, const std::string& preset = "slow") {
  const fs::path dir = testing::ScratchDir("run_e2e_" + name);
  const CliResult r =
      RunCli("simulate --texture procedural --preset " + preset + " --frames " +
             std::to_string(frames) + " --seed 3 --quiet --out " + (dir / preset).string());
  EXPECT_EQ(r.exit_code, 0) << r.all();
  return dir;
}

TEST(RunE2E, SlowGlobalShutterTracksEveryFrameWithSmallAte) {
  const fs::path dir = Simulate("slow_gs", 150);
  const RunMetrics m = RunAndEvaluate(dir / "slow" / "gs", dir / "out_slow", "--seed 1");
  EXPECT_EQ(m.frames, 150);
  EXPECT_EQ(m.lost, 0);
  // The random initial depth survives its first updates: the map is never started again (with
  // initial validity 0 the first regularisation emptied it, 7 restarts in 15 frames).
  EXPECT_EQ(m.reinitialisations, 0);
  const double ate_percent = 100.0 * m.ate_rmse_m / m.path_m;
  std::printf("slow GS: ATE %.4f m over %.3f m path = %.3f %%\n", m.ate_rmse_m, m.path_m,
              ate_percent);
  // The target is under 0.5 % of the path (0.1 % is where we want to be); the system reaches
  // 0.38 % on this sequence today (the run is deterministic). The bound catches regressions.
  EXPECT_LT(ate_percent, 0.5);
}

TEST(RunE2E, SameSeedGivesIdenticalTrajectoryBytes) {
  const fs::path dir = Simulate("determinism", 60);
  const RunMetrics a = RunAndEvaluate(dir / "slow" / "gs", dir / "det_a", "--seed 7");
  const RunMetrics b = RunAndEvaluate(dir / "slow" / "gs", dir / "det_b", "--seed 7");
  EXPECT_FALSE(a.traj_bytes.empty());
  EXPECT_EQ(a.traj_bytes, b.traj_bytes);
}

// A sequence shorter than the two-pass bootstrap's probe: the probe takes each frame once (not
// the last one again until its frame budget is spent), and the run then takes every frame once.
TEST(RunE2E, SequenceShorterThanTheProbeIsProbedOnceAndRunToTheEnd) {
  const fs::path dir = Simulate("short_probe", 20);
  for (const auto& [flags, probed] :
       {std::pair<std::string, int>{"--seed 1", 20},
        std::pair<std::string, int>{"--seed 1 --bootstrap-replay 8", 8}}) {
    const fs::path out = dir / ("run_" + std::to_string(probed));
    const RunMetrics m = RunAndEvaluate(dir / "slow" / "gs", out, flags);
    const auto summary = ReadJson(out / "summary.json");
    EXPECT_EQ(summary["bootstrap_replay"]["probe_frames"], probed) << flags;
    EXPECT_TRUE(summary["bootstrap_replay"]["seeded"].get<bool>()) << flags;
    EXPECT_EQ(m.frames, 20) << flags;
    EXPECT_EQ(m.lost, 0) << flags;
    EXPECT_EQ(summary["trajectory_lines"], 20) << flags;
  }
}

// The threaded runner (tracking, mapping and graph optimisation in three threads) on the same
// sequence as the synchronous one: every frame reaches the outputs, none is lost, and the ATE is
// within 1.5× the synchronous run's (the threaded run is not bit-reproducible: which frame
// overlaps which update depends on timing).
void ExpectThreadedCloseToSync(const std::string& preset, int frames) {
  const fs::path dir = Simulate("threaded_" + preset, frames, preset);
  const fs::path seq = dir / preset / "gs";
  const RunMetrics sync = RunAndEvaluate(seq, dir / "sync", "--seed 1");
  const RunMetrics threaded = RunAndEvaluate(seq, dir / "threaded", "--seed 1 --runner threaded");
  std::printf("%s: ATE sync %.4f m, threaded %.4f m (%.2fx)\n", preset.c_str(), sync.ate_rmse_m,
              threaded.ate_rmse_m, threaded.ate_rmse_m / sync.ate_rmse_m);
  const auto summary = ReadJson(dir / "threaded" / "summary.json");
  EXPECT_EQ(summary["runner"], "threaded");
  EXPECT_EQ(threaded.frames, frames);
  EXPECT_EQ(threaded.lost, 0);
  EXPECT_EQ(summary["trajectory_lines"], frames);
  EXPECT_EQ(ReadTumTrajectory((dir / "threaded" / "trajectory.txt").string()).poses.size(),
            static_cast<size_t>(frames));
  EXPECT_LE(threaded.ate_rmse_m, 1.5 * sync.ate_rmse_m);
}

TEST(RunE2E, ThreadedRunnerOnSlowLosesNoFrameWithinOneAndAHalfTimesTheSyncAte) {
  ExpectThreadedCloseToSync("slow", 150);
}

// Real rolling-shutter data (Kinect, TUM fr3_teddy, first 200 frames): the run must reach the
// end without losing track; its accuracy is recorded (time association with the 100 Hz
// motion-capture ground truth, Sim(3) alignment).
TEST(RunE2E, RealTeddySequenceRunsToTheEnd) {
  RSSLAM_REQUIRE_DATA("tum-fr3-teddy-first200");
  const fs::path seq = testing::SharedDataDir() / "tum-fr3-teddy-first200";
  const fs::path out = testing::ScratchDir("run_e2e_teddy");
  const CliResult run =
      RunCli("run --dataset " + seq.string() + " --calib " +
             (testing::SourceDir() / "tests/fixtures/calib/tum3_pinhole.yaml").string() +
             " --allow-missing-tail --quiet --seed 0 --out " + out.string());
  ASSERT_EQ(run.exit_code, 0) << run.all();
  const auto summary = ReadJson(out / "summary.json");
  EXPECT_EQ(summary["frames"], 200);
  EXPECT_EQ(summary["lost"], 0) << summary.dump();
  // frames.csv: one row per input frame after the header.
  std::ifstream frames(out / "frames.csv");
  int rows = 0;
  for (std::string line; std::getline(frames, line);) ++rows;
  EXPECT_EQ(rows, 201);

  const auto gt = ReadTumTrajectory((seq / "groundtruth.txt").string());
  const auto est = ReadTumTrajectory((out / "trajectory.txt").string());
  const eval::EvalResult r = AteByTime(gt.poses, est.poses);
  EXPECT_GE(r.pairs, 190u);
  Trajectory gt_span;
  for (const auto& p : gt.poses) {
    if (p.t >= est.poses.front().t && p.t <= est.poses.back().t) gt_span.push_back(p);
  }
  const double ate_percent = 100.0 * r.ate_m.rmse / PathLengthM(gt_span);
  std::printf("teddy: ATE %.4f m over %.3f m = %.2f %% (%zu pairs)\n", r.ate_m.rmse,
              PathLengthM(gt_span), ate_percent, r.pairs);
  // 2.4 % today (DSO: 0.29 %); the bound catches regressions, it is not the goal.
  EXPECT_LT(ate_percent, 4.0);
}

// The fast preset (≈1 m/s, a 60° rotation burst within the first 20 frames): the first keyframe
// leaves the view during the bootstrap. Measured: 0 of 150 frames lost, ATE 0.0122 m over
// 4.79 m = 0.26 % (117 frames were lost while keyframes waited for the bootstrap's end).
TEST(RunE2E, FastGlobalShutterTracksEveryFrame) {
  const fs::path dir = testing::ScratchDir("run_e2e_fast_gs");
  std::string log;
  ASSERT_EQ(
      RunCli("simulate --texture procedural --preset fast --frames 150 --seed 5 --quiet --out " +
                 (dir / "fast").string(),
             &log),
      0)
      << log;
  const RunMetrics m = RunAndEvaluate(dir / "fast" / "gs", dir / "out", "--seed 0");
  EXPECT_EQ(m.frames, 150);
  EXPECT_EQ(m.lost, 0);
  const double ate_percent = 100.0 * m.ate_rmse_m / m.path_m;
  std::printf("fast GS: ATE %.4f m over %.3f m = %.2f %%\n", m.ate_rmse_m, m.path_m, ate_percent);
  EXPECT_LT(ate_percent, 0.5);
}

// A frame relocalised onto an older keyframe, whose gradients were released when it was
// replaced: the frames after it must not refine that keyframe's depth (an internal check failed
// there once). This sequence and seed relocalise onto an older keyframe (rows of frames.csv);
// if a later change stops that, the test says so rather than passing without the case.
TEST(RunE2E, RelocalisingOntoAnOlderKeyframeRunsToTheEnd) {
  const fs::path dir = testing::ScratchDir("run_e2e_reloc_old_keyframe");
  // Fast motion, rolling shutter left uncorrected, and the random-depth start without the
  // two-pass bootstrap: tracking is lost often (the slow sequence with rectify-rotation did this
  // until the velocity window of three frames fixed that mode; with the two-pass bootstrap this
  // sequence relocalises onto the newest keyframe only).
  const CliResult sim =
      RunCli("simulate --texture procedural --preset fast --frames 80 --seed 5 --quiet --out " +
             (dir / "seq").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.all();
  const CliResult run =
      RunCli("run --dataset " + (dir / "seq" / "rs").string() + " --out " + (dir / "out").string() +
             " --quiet --seed 1 --rolling-shutter off --bootstrap-replay 0");
  ASSERT_EQ(run.exit_code, 0) << run.all();
  EXPECT_EQ(ReadJson(dir / "out" / "summary.json")["frames"], 80);
  // frames.csv: index,t_s,state,keyframe_id,...
  std::ifstream csv(dir / "out" / "frames.csv");
  std::string line;
  std::getline(csv, line);
  int newest_keyframe = -1;
  bool onto_older = false;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    ASSERT_GE(f.size(), 4u) << line;
    const int kf = std::stoi(f[3]);
    if (f[2] == "relocalised" && kf < newest_keyframe) onto_older = true;
    newest_keyframe = std::max(newest_keyframe, kf);
  }
  EXPECT_TRUE(onto_older) << "no relocalisation onto an older keyframe: the case is not covered";
}

TEST(RunE2E, BadInputGivesAClearErrorAndNonZeroExit) {
  const fs::path dir = testing::ScratchDir("run_e2e_bad_input");
  const CliResult missing = RunCli("run --dataset " + (dir / "does_not_exist").string() +
                                   " --out " + (dir / "x").string());
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.err.find("does_not_exist"), std::string::npos) << missing.all();
  const CliResult bad_mode = RunCli("run --dataset " + dir.string() + " --out " +
                                    (dir / "y").string() + " --rolling-shutter sideways");
  EXPECT_NE(bad_mode.exit_code, 0);
  EXPECT_NE(bad_mode.err.find("rolling-shutter"), std::string::npos) << bad_mode.all();
  const CliResult bad_readout = RunCli("run --dataset " + dir.string() + " --out " +
                                       (dir / "z").string() + " --readout soon");
  EXPECT_NE(bad_readout.exit_code, 0);
  EXPECT_NE(bad_readout.err.find("--readout: expected a number"), std::string::npos)
      << bad_readout.all();
}

// A rolling-shutter mode on a calibration without a readout time would silently equal `off`;
// the run says so (one line naming the calibration) and still runs. With a readout, no warning.
TEST(RunE2E, RollingShutterModeWithoutReadoutWarns) {
  const fs::path dir = testing::ScratchDir("run_e2e_no_readout");
  ASSERT_EQ(RunCli("simulate --texture procedural --preset slow --frames 3 --width 320 --height "
                   "240 --quiet --out " +
                   (dir / "seq").string())
                .exit_code,
            0);
  const std::string warning = "no rolling-shutter readout time";
  const CliResult gs = RunCli("run --dataset " + (dir / "seq" / "gs").string() + " --out " +
                              (dir / "gs").string() + " --rolling-shutter rectify");
  EXPECT_EQ(gs.exit_code, 0) << gs.all();
  EXPECT_NE(gs.err.find(warning), std::string::npos) << gs.all();
  EXPECT_NE(gs.err.find("camera.yaml"), std::string::npos) << gs.all();
  const CliResult given =
      RunCli("run --dataset " + (dir / "seq" / "gs").string() + " --out " +
             (dir / "given").string() + " --rolling-shutter rectify --readout 0.02");
  EXPECT_EQ(given.exit_code, 0) << given.all();
  EXPECT_EQ(given.err.find(warning), std::string::npos) << given.all();
  const CliResult rs = RunCli("run --dataset " + (dir / "seq" / "rs").string() + " --out " +
                              (dir / "rs").string() + " --rolling-shutter rectify");
  EXPECT_EQ(rs.exit_code, 0) << rs.all();
  EXPECT_EQ(rs.err.find(warning), std::string::npos) << rs.all();
  const CliResult off =
      RunCli("run --dataset " + (dir / "seq" / "gs").string() + " --out " + (dir / "off").string());
  EXPECT_EQ(off.err.find(warning), std::string::npos) << off.all();
}

// One readout story: the log's first lines and summary.json say which camera and readout a run
// used and where the readout came from; a --readout that mode off ignores is a warning, which
// --quiet does not silence (it silences progress only).
TEST(RunE2E, TheLogAndSummaryStateTheCameraAndTheReadoutsSource) {
  const fs::path dir = testing::ScratchDir("run_e2e_camera_log");
  ASSERT_EQ(RunCli("simulate --texture procedural --preset slow --frames 4 --width 320 --height "
                   "240 --quiet --out " +
                   (dir / "seq").string())
                .exit_code,
            0);
  const fs::path rs = dir / "seq" / "rs";
  const CliResult flag =
      RunCli("run --dataset " + rs.string() + " --out " + (dir / "flag").string() +
             " --rolling-shutter rectify --readout 0.02");
  ASSERT_EQ(flag.exit_code, 0) << flag.all();
  EXPECT_EQ(flag.out.rfind("camera: pinhole 320x240", 0), 0u) << flag.out;
  EXPECT_NE(flag.out.find("readout: 0.02 s from --readout"), std::string::npos) << flag.out;
  EXPECT_NE(flag.out.find("frame interval 33.3 ms"), std::string::npos) << flag.out;
  nlohmann::json camera = ReadJson(dir / "flag" / "summary.json")["camera"];
  EXPECT_EQ(camera["model"], "pinhole");
  EXPECT_EQ(camera["distortion"].size(), 0u);
  EXPECT_EQ(camera["readout_s"], 0.02);
  EXPECT_EQ(camera["readout_source"], "flag");
  EXPECT_NEAR(camera["frame_interval_s"].get<double>(), 1.0 / 30, 1e-9);

  const CliResult file = RunCli("run --dataset " + rs.string() + " --out " +
                                (dir / "file").string() + " --rolling-shutter rectify --quiet");
  ASSERT_EQ(file.exit_code, 0) << file.all();
  EXPECT_EQ(file.out.find("camera:"), std::string::npos) << file.out;  // --quiet: no log
  camera = ReadJson(dir / "file" / "summary.json")["camera"];
  EXPECT_EQ(camera["readout_s"], 0.03);
  EXPECT_EQ(camera["readout_source"], "calibration");
  EXPECT_EQ(camera["readout_from"], (rs / "camera.yaml").string());

  const CliResult off = RunCli("run --dataset " + rs.string() + " --out " + (dir / "off").string() +
                               " --readout 0.02 --quiet");
  ASSERT_EQ(off.exit_code, 0) << off.all();
  EXPECT_NE(off.err.find("warning: --readout 0.02 has no effect with --rolling-shutter off"),
            std::string::npos)
      << off.all();
}

// --start N keeps the dataset's frame index: frames.csv starts at N, at the N-th time.
TEST(RunE2E, StartKeepsTheDatasetsFrameIndex) {
  const fs::path dir = testing::ScratchDir("run_e2e_start");
  ASSERT_EQ(RunCli("simulate --texture procedural --preset slow --frames 8 --width 320 --height "
                   "240 --quiet --out " +
                   (dir / "seq").string())
                .exit_code,
            0);
  const CliResult r = RunCli("run --dataset " + (dir / "seq" / "gs").string() + " --out " +
                             (dir / "out").string() + " --start 3 --max-frames 4 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  std::istringstream csv(testing::ReadText(dir / "out" / "frames.csv"));
  std::string line;
  std::getline(csv, line);  // header
  std::vector<int> index;
  std::vector<double> t;
  while (std::getline(csv, line)) {
    index.push_back(std::stoi(line.substr(0, line.find(','))));
    t.push_back(std::stod(line.substr(line.find(',') + 1)));
  }
  EXPECT_EQ(index, (std::vector<int>{3, 4, 5, 6}));
  ASSERT_EQ(t.size(), 4u);
  EXPECT_NEAR(t[0], 3.0 / 30, 1e-6);
}

// Video with --timestamps: the trajectory carries those stamps, not index / fps.
TEST(RunE2E, VideoWithTimestampsGivesThoseStampsInTheTrajectory) {
  const fs::path dir = testing::ScratchDir("run_e2e_video_stamps");
  const int frames = 24;
  ASSERT_EQ(
      RunCli("simulate --texture procedural --preset slow --frames " + std::to_string(frames) +
             " --width 320 --height 240 --quiet --out " + (dir / "seq").string())
          .exit_code,
      0);
  const fs::path video_dir = dir / "video";
  fs::create_directories(video_dir);
  fs::copy_file(dir / "seq" / "gs" / "camera.yaml", video_dir / "camera.yaml");
  {
    cv::VideoWriter writer((video_dir / "clip.avi").string(), cv::CAP_OPENCV_MJPEG,
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, cv::Size(320, 240),
                           /*isColor=*/false);
    ASSERT_TRUE(writer.isOpened()) << "OpenCV's built-in MJPEG writer is unavailable";
    for (int k = 0; k < frames; ++k) {
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", k);
      writer.write(
          cv::imread((dir / "seq" / "gs" / "images" / name).string(), cv::IMREAD_GRAYSCALE));
    }
  }
  // A phone's uneven stamps around 30 Hz (the container says 25).
  std::vector<double> stamps;
  std::ofstream list(video_dir / "stamps.txt");
  list.precision(12);
  for (int k = 0; k < frames; ++k) {
    stamps.push_back(1000.0 + k / 30.0 + (k % 3 == 1 ? 0.002 : 0.0));
    list << stamps.back() << "\n";
  }
  list.close();
  const CliResult r = RunCli("run --dataset " + (video_dir / "clip.avi").string() + " --out " +
                             (dir / "out").string() + " --timestamps " +
                             (video_dir / "stamps.txt").string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const auto est = ReadTumTrajectory((dir / "out" / "trajectory.txt").string());
  ASSERT_GE(est.poses.size(), static_cast<size_t>(frames / 2)) << r.all();
  for (const auto& p : est.poses) {
    double nearest = 1e9;
    for (double s : stamps) nearest = std::min(nearest, std::abs(s - p.t));
    EXPECT_LT(nearest, 1e-6) << p.t;
  }
  EXPECT_NEAR(est.poses.front().t, stamps.front(), 1e-6);
}

}  // namespace
}  // namespace rsslam
