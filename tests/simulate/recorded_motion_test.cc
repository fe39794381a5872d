// Twins along recorded motion (`rsslam simulate --trajectory`): the written ground truth is the
// smoothed recording moved by the similarity sequence.json states; on the real recordings in
// ../shared/data the smoothing stays within the motion capture's noise, keeps the angular-rate
// statistics of a 30 Hz difference of the raw samples, and every twin of
// scripts/real-motion-twins.sh renders and runs in every rolling-shutter mode.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "rsslam/io/trajectory_io.h"
#include "rsslam/sim/recorded_trajectory.h"
#include "rsslam/sim/sim.h"
#include "rsslam/util/error.h"
#include "rsslam/util/text.h"
#include "support/cli.h"
#include "support/test_paths.h"

namespace rsslam::testing {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

// A hand-held-like recording at 120 Hz from stamp 50 s: the handheld preset, with 0.5 mm / 0.1°
// jitter, written as a TUM file.
fs::path WriteRecording(const fs::path& dir, Trajectory* samples) {
  sim::SceneOptions so;
  so.texels_per_m = 40;
  sim::MotionOptions mo;
  mo.preset = sim::MotionPreset::kHandheld;
  mo.seed = 7;
  mo.duration_s = 6.0;
  const sim::ContinuousTrajectory truth = sim::MakeTrajectory(mo, sim::Scene::Build(so));
  uint64_t state = 12345;
  auto noise = [&state] {  // a small deterministic LCG: uniform in [-1, 1]
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-52 - 1.0;
  };
  for (int i = 0; i <= 720; ++i) {
    const double t = i / 120.0;
    const SE3 T = truth.T_w_c(t);
    const Vec3 dp(noise(), noise(), noise()), dr(noise(), noise(), noise());
    samples->push_back(
        {50.0 + t, SE3(T.so3() * SO3::Exp(0.1 * kDeg * dr), T.translation() + 0.5e-3 * dp)});
  }
  const fs::path file = dir / "recording.txt";
  WriteTumTrajectory(file.string(), *samples);
  *samples = ReadTumTrajectory(file.string()).poses;  // what simulate reads
  return file;
}

TEST(RecordedMotionTwin, GroundTruthIsTheSmoothedRecordingMovedByTheStatedSimilarity) {
  const fs::path dir = ScratchDir("recorded_twin_gt");
  Trajectory samples;
  const fs::path rec = WriteRecording(dir, &samples);
  const CliResult r = RunCli("simulate --trajectory " + rec.string() +
                             " --start 1.0 --frames 40 --width 96 --height 72 --fx 75 "
                             "--texture procedural --quiet --out " +
                             (dir / "twin").string());
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const nlohmann::json seq = ReadJson(dir / "twin" / "sequence.json");
  const nlohmann::json& pl = seq["motion"]["placement"];
  const double scale = pl["scale"].get<double>();
  const SO3 R(Eigen::Quaterniond(pl["R_xyzw"][3].get<double>(), pl["R_xyzw"][0].get<double>(),
                                 pl["R_xyzw"][1].get<double>(), pl["R_xyzw"][2].get<double>()));
  const Vec3 t(pl["t"][0].get<double>(), pl["t"][1].get<double>(), pl["t"][2].get<double>());
  const double start_stamp = seq["motion"]["start_stamp_s"].get<double>();
  EXPECT_NEAR(start_stamp, 51.0, 1e-9);
  EXPECT_EQ(scale, 1.0);

  // The smoothed recording, made independently from the same samples.
  sim::RecordedMotionOptions o;
  o.start_s = 1.0;
  o.duration_s = 39.0 / 30.0 + 0.030;
  const sim::RecordedMotion smoothed(samples, o, rec.string());
  for (const char* which : {"gs", "rs"}) {
    for (const char* file : {"groundtruth.txt", "groundtruth_dense.txt"}) {
      const Trajectory gt = ReadTumTrajectory((dir / "twin" / which / file).string()).poses;
      ASSERT_GE(gt.size(), 40u);
      double worst_m = 0, worst_rad = 0;
      for (const StampedPose& p : gt) {
        const SE3 T_rec = smoothed.T_rec_c(start_stamp + p.t);
        const Vec3 p_expected = scale * (R * T_rec.translation()) + t;
        worst_m = std::max(worst_m, (p.T_w_c.translation() - p_expected).norm());
        worst_rad = std::max(worst_rad, (p.T_w_c.so3().Inverse() * (R * T_rec.so3())).Log().norm());
      }
      EXPECT_LT(worst_m, 1e-6) << which << "/" << file;
      EXPECT_LT(worst_rad, 1e-6) << which << "/" << file;
    }
  }
  // The statistics before and after smoothing are reported.
  const nlohmann::json& rate = seq["motion"]["angular_rate_dps"];
  EXPECT_GT(rate["raw_samples"]["mean"].get<double>(), rate["smoothed"]["mean"].get<double>());
  EXPECT_GT(seq["path_length_m"].get<double>(), 0.05);
}

TEST(RecordedMotionTwin, AStretchAcrossAGapIsRefusedNamingTheTime) {
  const fs::path dir = ScratchDir("recorded_twin_gap");
  Trajectory samples;
  WriteRecording(dir, &samples);
  Trajectory gappy;
  for (const StampedPose& p : samples) {
    if (p.t < 53.21 || p.t > 53.49) gappy.push_back(p);
  }
  WriteTumTrajectory((dir / "gappy.txt").string(), gappy);
  const CliResult r = RunCli("simulate --trajectory " + (dir / "gappy.txt").string() +
                             " --start 2 --frames 60 --quiet --out " + (dir / "twin").string());
  EXPECT_EQ(r.exit_code, 2) << r.all();
  EXPECT_NE(r.all().find("gappy.txt"), std::string::npos) << r.all();
  EXPECT_NE(r.all().find("gap: no sample from 3.208 s to 3.492 s"), std::string::npos) << r.all();
  EXPECT_FALSE(fs::exists(dir / "twin" / "gs" / "groundtruth.txt"));
}

// RMS distance of the smoothed curve from the raw samples (its own stretch), and the largest
// excursion beyond the samples' bounding box over 2 bins around any time (overshoot).
struct Fit {
  double rms_m = 0, rms_deg = 0, overshoot_m = 0;
};
Fit FitToSamples(const Trajectory& samples, const sim::RecordedMotion& m) {
  Fit f;
  const double t0 = m.start_stamp_s(), t1 = t0 + m.duration_s();
  int n = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const StampedPose& s = samples[i];
    if (s.t < t0 || s.t > t1) continue;
    const SE3 T = m.T_rec_c(s.t);
    f.rms_m += (T.translation() - s.T_w_c.translation()).squaredNorm();
    f.rms_deg += std::pow((T.so3().Inverse() * s.T_w_c.so3()).Log().norm() / kDeg, 2);
    ++n;
    Vec3 lo = s.T_w_c.translation(), hi = lo;
    for (size_t j = i; j > 0 && samples[j - 1].t >= s.t - 2.0 / 30.0; --j) {
      lo = lo.cwiseMin(samples[j - 1].T_w_c.translation());
      hi = hi.cwiseMax(samples[j - 1].T_w_c.translation());
    }
    for (size_t j = i + 1; j < samples.size() && samples[j].t <= s.t + 2.0 / 30.0; ++j) {
      lo = lo.cwiseMin(samples[j].T_w_c.translation());
      hi = hi.cwiseMax(samples[j].T_w_c.translation());
    }
    const Vec3 out = (T.translation() - hi).cwiseMax(lo - T.translation()).cwiseMax(0.0);
    f.overshoot_m = std::max(f.overshoot_m, out.maxCoeff());
  }
  f.rms_m = std::sqrt(f.rms_m / n);
  f.rms_deg = std::sqrt(f.rms_deg / n);
  return f;
}

TEST(RecordedMotionTwin, SmoothedFr1XyzStaysWithinTheMocapNoiseAndDoesNotOvershoot) {
  RSSLAM_REQUIRE_DATA("trajectory-eval-data/evo-testdata/freiburg1_xyz-groundtruth.txt");
  const std::string file =
      (SharedDataDir() / "trajectory-eval-data/evo-testdata/freiburg1_xyz-groundtruth.txt")
          .string();
  const Trajectory samples = ReadTumTrajectory(file).poses;
  // The two gap-free stretches, before and after the gap at 10.2 s.
  for (const auto& [start, duration] : {std::pair{0.05, 10.0}, std::pair{10.35, 19.5}}) {
    sim::RecordedMotionOptions o;
    o.start_s = start;
    o.duration_s = duration;
    const Fit f = FitToSamples(samples, sim::RecordedMotion(samples, o, file));
    std::printf("fr1_xyz from %.2f s: RMS %.2f mm, %.3f deg from the samples, overshoot %.2f mm\n",
                start, 1e3 * f.rms_m, f.rms_deg, 1e3 * f.overshoot_m);
    EXPECT_LT(f.rms_m, 2e-3);
    EXPECT_LT(f.rms_deg, 0.2);
    EXPECT_LT(f.overshoot_m, 0.1e-3);
  }
  sim::RecordedMotionOptions across;
  across.start_s = 5.0;
  across.duration_s = 10.0;
  EXPECT_THROW(sim::RecordedMotion(samples, across, file), InputError);
}

TEST(RecordedMotionTwin, SmoothedTeddyKeepsTheAngularRateOfA30HzDifference) {
  RSSLAM_REQUIRE_DATA("tum-fr3-teddy-first200/groundtruth.txt");
  const std::string file = (SharedDataDir() / "tum-fr3-teddy-first200/groundtruth.txt").string();
  const Trajectory samples = ReadTumTrajectory(file).poses;
  auto m = std::make_shared<sim::RecordedMotion>(samples, sim::RecordedMotionOptions{}, file);
  const double t0 = m->start_stamp_s(), t1 = t0 + m->duration_s();
  const sim::RateStats raw = sim::RawAngularRate(samples, t0, t1, 0.0);
  const sim::RateStats raw30 = sim::RawAngularRate(samples, t0, t1, 30.0);
  const sim::RateStats smooth =
      sim::MeasureAngularRate(sim::ContinuousTrajectory::FromCurve(m), 1e-3);
  std::printf(
      "teddy angular rate mean / p95 / max: raw %.1f / %.1f / %.1f, 30 Hz %.1f / %.1f / "
      "%.1f, smoothed %.1f / %.1f / %.1f deg/s\n",
      raw.mean, raw.p95, raw.max, raw30.mean, raw30.p95, raw30.max, smooth.mean, smooth.p95,
      smooth.max);
  EXPECT_NEAR(smooth.mean, raw30.mean, 0.1 * raw30.mean);
  EXPECT_NEAR(smooth.p95, raw30.p95, 0.1 * raw30.p95);
  // The README's figures for the recording (28 / 55 deg/s).
  EXPECT_NEAR(raw30.mean, 28.0, 1.5);
  EXPECT_NEAR(raw30.p95, 55.0, 2.5);
}

// Every twin of the script, short and small, renders, and `rsslam run` finishes on it in every
// rolling-shutter mode (and GS off), with a trajectory written.
TEST(RecordedMotionTwin, EveryTwinOfTheScriptRendersAndRunsInEveryMode) {
  RSSLAM_REQUIRE_DATA("trajectory-eval-data/evo-testdata");
  RSSLAM_REQUIRE_DATA("tum-fr3-teddy-first200/groundtruth.txt");
  const fs::path dir = ScratchDir("recorded_twin_set");
  const std::string env =
      "RSSLAM_DATA_DIR='" + SharedDataDir().string() + "' RSSLAM_CLI='" + CliPath().string() + "' ";
  const std::string script = (SourceDir() / "scripts" / "real-motion-twins.sh").string();
  ASSERT_EQ(
      std::system(
          (env + "bash '" + script + "' --list > '" + (dir / "list.txt").string() + "'").c_str()),
      0);
  const std::vector<std::string> twins = ReadLines((dir / "list.txt").string());
  ASSERT_GE(twins.size(), 7u);
  const std::string make = env + "bash '" + script + "' --out '" + (dir / "twins").string() +
                           "' --frames 24 --width 192 --height 144 --fx 150 > '" +
                           (dir / "make.log").string() + "' 2>&1";
  EXPECT_EQ(std::system(make.c_str()), 0) << ReadText(dir / "make.log");
  for (const std::string& name : twins) {
    const fs::path twin = dir / "twins" / name;
    ASSERT_TRUE(fs::exists(twin / "rs" / "groundtruth.txt")) << name << "\n"
                                                             << ReadText(dir / "make.log");
    for (const std::string mode : {"off", "rectify-rotation", "rectify", "aware"}) {
      const fs::path run = dir / "runs" / (name + "_" + mode);
      const CliResult r = RunCli("run --dataset " + (twin / "rs").string() + " --out " +
                                 run.string() + " --rolling-shutter " + mode + " --quiet");
      EXPECT_EQ(r.exit_code, 0) << name << " " << mode << "\n" << r.all();
      EXPECT_TRUE(fs::exists(run / "trajectory.txt")) << name << " " << mode;
    }
    const CliResult gs = RunCli("run --dataset " + (twin / "gs").string() + " --out " +
                                (dir / "runs" / (name + "_gs")).string() + " --quiet");
    EXPECT_EQ(gs.exit_code, 0) << name << " GS\n" << gs.all();
  }
}

}  // namespace
}  // namespace rsslam::testing
