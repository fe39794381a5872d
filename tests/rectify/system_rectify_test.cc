// The system's rolling-shutter path on a simulated medium-speed sequence: the image tracking and
// depth use (System::last_processed_image) must be closer to the global-shutter frame of the same
// first-row time than the raw rolling-shutter frame — with the true motion (through the
// experiments' seam, experiments/oracle_hooks.h), and with the motion the system predicts from
// its own tracking (which checks the time direction, the frames and the units of the prediction
// against the simulator's ground truth).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "rsslam/experiments/oracle_hooks.h"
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
  options.rolling_shutter.rectify.motion = source;
  experiments::SimulatorTruth truth;
  truth.T_w_c_at = T_w_c;
  experiments::OracleOptions oracle;
  oracle.known_motion = true;
  oracle.plane_depth_m = 2.5;
  experiments::OracleHooks hooks(options, truth, oracle);
  System slam(options, known_motion ? &hooks : nullptr);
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
  // Rectification starts after the bootstrap (20 frames).
  const Closeness c =
      RunSequence(RollingShutterMode::kRectify, RsMotionSource::kVelocity, true, 28, 21);
  std::printf("known motion: RMS to GS raw %.2f  processed %.2f\n", c.raw, c.processed);
  EXPECT_GT(c.raw, 3.0);  // the sequence moves enough to show the effect
  EXPECT_LT(c.processed, 0.3 * c.raw);
}

TEST(SystemRectify, PredictedMotionMakesTheProcessedFrameCloserToGlobalShutter) {
  // The prediction comes from tracking against the random initial depth at first, and the
  // system does not rectify during the bootstrap (20 frames): compare the frames after it.
  for (RsMotionSource source : {RsMotionSource::kVelocity, RsMotionSource::kKeyframe}) {
    const Closeness c = RunSequence(RollingShutterMode::kRectifyRotation, source, false, 30, 21);
    const char* name = EnumName(source, RsMotionSourceNames());
    std::printf("%s: tracked %d  RMS to GS raw %.2f  processed %.2f\n", name, c.tracked, c.raw,
                c.processed);
    EXPECT_GE(c.tracked, 29) << name;
    EXPECT_GT(c.raw, 3.0);
    // Measured after the bootstrap: keyframe 0.45, velocity 0.80 of the raw distance (the
    // velocity source's one-frame window follows tracking noise; see RollingShutterOptions).
    const double bound = source == RsMotionSource::kKeyframe ? 0.6 : 0.9;
    EXPECT_LT(c.processed, bound * c.raw) << name;
  }
}

TEST(SystemRectify, OffModeProcessesTheRawFrame) {
  const Closeness c = RunSequence(RollingShutterMode::kOff, RsMotionSource::kVelocity, false, 4, 1);
  EXPECT_DOUBLE_EQ(c.processed, c.raw);
}

}  // namespace
}  // namespace rsslam::system
