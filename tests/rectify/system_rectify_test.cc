// The system's rolling-shutter path on a simulated medium-speed sequence: the image tracking and
// depth use (System::last_processed_image) must be closer to the global-shutter frame of the same
// first-row time than the raw rolling-shutter frame — with the true motion (SetKnownMotion), and
// with the motion the system predicts from its own tracking (which checks the time direction,
// the frames and the units of the prediction against the simulator's ground truth).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "rsslam/rs/invalid_region.h"
#include "rsslam/rs/rectifier.h"
#include "rsslam/sim/sim.h"
#include "rsslam/system/system.h"

namespace rsslam::system {
namespace {

sim::Renderer MakeRenderer() {
  sim::SceneOptions so;
  so.seed = 2;
  so.texels_per_m = 80;  // a cheap scene
  const PinholeCamera cam = PinholeCamera::Centred(320, 240, 250);
  sim::RenderOptions ro;
  ro.supersample = 2;
  ro.supersample_all = true;
  return sim::Renderer(sim::Scene::Build(so), cam, ro);
}

double Rms(const ImageF& a, const ImageF& b, const ImageF& gs_depth) {
  double s = 0;
  long n = 0;
  for (int y = 12; y < a.height() - 12; ++y) {
    for (int x = 12; x < a.width() - 12; ++x) {
      if (!(gs_depth(x, y) > 0)) continue;
      s += std::pow(a(x, y) - b(x, y), 2);
      ++n;
    }
  }
  return std::sqrt(s / n);
}

struct Closeness {
  double raw = 0, processed = 0;  // mean RMS to GS over the compared frames
  int tracked = 0;
};

// Feeds `frames` RS frames of the medium preset; compares the processed image of each tracked
// frame from `first_compared` on with the GS frame.
Closeness RunSequence(RollingShutterMode mode, RsMotionSource source, bool known_motion, int frames,
                      int first_compared) {
  const sim::Renderer renderer = MakeRenderer();
  sim::MotionOptions mo;
  mo.preset = sim::MotionPreset::kMedium;
  mo.seed = 3;
  const sim::ContinuousTrajectory traj = sim::MakeTrajectory(mo, renderer.scene());
  const auto T_w_c = [&traj](double t) { return traj.T_w_c(t); };
  SystemOptions options;
  options.camera = renderer.camera();
  options.timing.readout_s = 0.03;
  options.rolling_shutter.mode = mode;
  options.rolling_shutter.motion = source;
  System slam(options);
  if (known_motion) slam.SetKnownMotion(T_w_c, 2.5);
  Closeness c;
  int compared = 0;
  for (int k = 0; k < frames; ++k) {
    const double t = 1.0 + k / 30.0;
    const ImageF rs = renderer.RenderRollingShutter(T_w_c, t, options.timing.readout_s);
    const FrameResult r = slam.Feed(k, t, rs);
    if (!r.tracked()) continue;
    ++c.tracked;
    if (k < first_compared) continue;
    const sim::RenderedFrame gs = renderer.RenderGlobalShutter(traj.T_w_c(t));
    c.raw += Rms(rs, gs.image, gs.depth);
    c.processed += Rms(slam.last_processed_image(), gs.image, gs.depth);
    ++compared;
  }
  EXPECT_GT(compared, 0);
  c.raw /= std::max(1, compared);
  c.processed /= std::max(1, compared);
  return c;
}

TEST(SystemRectify, KnownMotionMakesTheProcessedFrameSeventyPercentCloserToGlobalShutter) {
  const Closeness c =
      RunSequence(RollingShutterMode::kRectify, RsMotionSource::kVelocity, true, 8, 1);
  std::printf("known motion: RMS to GS raw %.2f  processed %.2f\n", c.raw, c.processed);
  EXPECT_GT(c.raw, 3.0);  // the sequence moves enough to show the effect
  EXPECT_LT(c.processed, 0.3 * c.raw);
}

TEST(SystemRectify, PredictedMotionMakesTheProcessedFrameCloserToGlobalShutter) {
  // The prediction comes from tracking against the random initial depth at first, and the
  // system does not rectify during the bootstrap (20 frames): compare the frames after it.
  for (RsMotionSource source : {RsMotionSource::kVelocity, RsMotionSource::kKeyframe}) {
    const Closeness c = RunSequence(RollingShutterMode::kRectifyRotation, source, false, 30, 21);
    std::printf("%s: tracked %d  RMS to GS raw %.2f  processed %.2f\n", ToString(source), c.tracked,
                c.raw, c.processed);
    EXPECT_GE(c.tracked, 29) << ToString(source);
    EXPECT_GT(c.raw, 3.0);
    // Measured after the bootstrap: keyframe 0.45, velocity 0.80 of the raw distance (the
    // velocity source's one-frame window follows tracking noise; see RollingShutterOptions).
    const double bound = source == RsMotionSource::kKeyframe ? 0.6 : 0.9;
    EXPECT_LT(c.processed, bound * c.raw) << ToString(source);
  }
}

TEST(SystemRectify, KeyframeGetsNoDepthOnTheRectifiersBorderFill) {
  // A fast pan during the first frame's readout (3 rad/s: the rectified image's source leaves
  // the RS image over a band ~20 px wide). The first keyframe is rectified with the known motion;
  // its random initial depth must not cover that band (the border fill is textured: stretched
  // rows of the RS image's edge column), or tracking and depth would treat it as scene.
  const sim::Renderer renderer = MakeRenderer();
  sim::MotionOptions mo;
  mo.preset = sim::MotionPreset::kMedium;
  mo.seed = 3;
  const SE3 T_w_0 = sim::MakeTrajectory(mo, renderer.scene()).T_w_c(1.0);
  const Vec6 xi = (Vec6() << 0, 0, 0, 0, 3.0, 0).finished();
  const auto T_w_c = [&](double t) { return T_w_0 * SE3::Exp((t - 1.0) * xi); };
  SystemOptions options;
  options.camera = renderer.camera();
  options.timing.readout_s = 0.03;
  options.rolling_shutter.mode = RollingShutterMode::kRectifyRotation;  // exact for a pure pan
  options.rolling_shutter.suppress_invalid = true;
  System slam(options);
  slam.SetKnownMotion(T_w_c, 2.5);
  const ImageF raw = renderer.RenderRollingShutter(T_w_c, 1.0, options.timing.readout_s);
  ASSERT_TRUE(slam.Feed(0, 1.0, raw).tracked());

  // Where the rectified image has no source, as the rectifier reports it.
  rs::RectifierOptions ro;
  ro.model = rs::RectifyModel::kRotation;
  const rs::IntraFrameMotion motion(1.0, T_w_c(1.0), 1.03, T_w_c(1.03));
  const rs::RowWarp warp(options.camera, options.timing, motion, 1.0, ro);
  ImageF rect;
  std::vector<uint8_t> valid;
  rs::RectifyImage(raw, warp, &rect, &valid);
  int invalid = 0;
  for (uint8_t v : valid) invalid += v ? 0 : 1;
  ASSERT_GT(invalid, options.camera.width * options.camera.height / 30);

  // The first keyframe defines the world frame: its points project to their own pixels.
  int in_band = 0, total = 0;
  for (const PlyPoint& p : slam.PointCloud(1e9f, 0)) {
    const Eigen::Vector2d px = options.camera.Project(Vec3(p.x, p.y, p.z));
    const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
    ASSERT_TRUE(x >= 0 && y >= 0 && x < options.camera.width && y < options.camera.height);
    ++total;
    if (!valid[static_cast<size_t>(y) * options.camera.width + x]) ++in_band;
  }
  std::printf("keyframe points %d, in the border fill %d (fill %d px)\n", total, in_band, invalid);
  EXPECT_GT(total, 2000);  // the valid part is textured
  EXPECT_EQ(in_band, 0);
}

TEST(SystemRectify, DelayedDepthRectificationUsesTheNextFramesPoseAndLosesNoUpdate) {
  // Rectify mode with RollingShutterOptions::delayed_depth_rectification: after the bootstrap
  // each depth update waits for the next frame and is rectified again with the motion between
  // the two tracked poses. That image (of frame k, seen after feeding frame k+1) must be closer
  // to the GS frame of frame k than the raw frame and the tracked image, and every tracked frame
  // must still reach the mapping stage exactly once (the last one at Finish).
  const sim::Renderer renderer = MakeRenderer();
  sim::MotionOptions mo;
  mo.preset = sim::MotionPreset::kMedium;
  mo.seed = 3;
  const sim::ContinuousTrajectory traj = sim::MakeTrajectory(mo, renderer.scene());
  const auto T_w_c = [&traj](double t) { return traj.T_w_c(t); };
  for (const bool delayed : {false, true}) {
    SystemOptions options;
    options.camera = renderer.camera();
    options.timing.readout_s = 0.03;
    options.rolling_shutter.mode = RollingShutterMode::kRectify;
    options.rolling_shutter.delayed_depth_rectification = delayed;
    System slam(options);
    double raw_rms = 0, processed_rms = 0, rerectified_rms = 0;
    int compared = 0;
    int64_t rerectified_before = 0;
    ImageF previous_raw, previous_processed;
    double previous_t = 0;
    const int frames = 30;
    for (int k = 0; k < frames; ++k) {
      const double t = 1.0 + k / 30.0;
      const ImageF rs = renderer.RenderRollingShutter(T_w_c, t, options.timing.readout_s);
      slam.Feed(k, t, rs);
      if (slam.stats().depth_rerectified > rerectified_before) {
        // Frame k-1's depth image, rectified with its pose and frame k's.
        const sim::RenderedFrame gs = renderer.RenderGlobalShutter(traj.T_w_c(previous_t));
        raw_rms += Rms(previous_raw, gs.image, gs.depth);
        processed_rms += Rms(previous_processed, gs.image, gs.depth);
        rerectified_rms += Rms(slam.last_rerectified_image(), gs.image, gs.depth);
        ++compared;
      }
      rerectified_before = slam.stats().depth_rerectified;
      previous_raw = rs;
      previous_processed = slam.last_processed_image();
      previous_t = t;
    }
    slam.Finish();
    const SystemStats& st = slam.stats();
    EXPECT_EQ(st.lost, 0) << delayed;
    EXPECT_EQ(st.relocalised + st.reinitialisations, 0) << delayed;
    EXPECT_EQ(st.depth_updates + st.depth_skipped + st.depth_dropped_stale + (st.keyframes - 1),
              st.tracked - 1)
        << delayed;
    if (!delayed) {
      EXPECT_EQ(st.depth_rerectified, 0);
      continue;
    }
    // The frames after the bootstrap (20) but a keyframe's and the last.
    EXPECT_GE(compared, 5);
    raw_rms /= std::max(1, compared);
    processed_rms /= std::max(1, compared);
    rerectified_rms /= std::max(1, compared);
    std::printf(
        "delayed depth rectification: %d frames, RMS to GS raw %.2f  tracked %.2f  rectified "
        "again %.2f\n",
        compared, raw_rms, processed_rms, rerectified_rms);
    EXPECT_GT(raw_rms, 3.0);
    EXPECT_LT(rerectified_rms, 0.5 * raw_rms);
    // The motion between the two tracked poses is closer to the readout's than the velocity
    // window's the tracked image was rectified with (measured: 2.20 vs 3.94 grey levels).
    EXPECT_LT(rerectified_rms, 0.8 * processed_rms);
  }
}

TEST(SystemRectify, OffModeProcessesTheRawFrame) {
  const Closeness c = RunSequence(RollingShutterMode::kOff, RsMotionSource::kVelocity, false, 4, 1);
  EXPECT_DOUBLE_EQ(c.processed, c.raw);
}

}  // namespace
}  // namespace rsslam::system
