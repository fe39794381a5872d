#include "rsslam/sim/recorded_trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rsslam/sim/random.h"
#include "rsslam/sim/sim.h"
#include "rsslam/testing/sim_scene.h"
#include "rsslam/util/error.h"

namespace rsslam::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A smooth hand-like motion: the handheld preset in the small room.
ContinuousTrajectory TrueMotion() {
  MotionOptions o;
  o.preset = MotionPreset::kHandheld;
  o.seed = 4;
  o.duration_s = 12.0;
  return MakeTrajectory(o, testing::SmallRoom());
}

// The true motion sampled at `rate_hz` from stamp 100 s with Gaussian jitter of sigma_m in
// position and sigma_deg per rotation axis (mocap noise), and optionally samples left out from
// gap_from to gap_to (seconds after the first sample).
Trajectory Record(const ContinuousTrajectory& truth, double rate_hz, double sigma_m,
                  double sigma_deg, double gap_from = -1, double gap_to = -1) {
  Rng rng(11);
  Trajectory samples;
  for (int i = 0; i / rate_hz <= truth.duration_s(); ++i) {
    const double t = i / rate_hz;
    if (t > gap_from && t < gap_to) continue;
    const SE3 T = truth.T_w_c(t);
    const Vec3 dp(rng.Normal(), rng.Normal(), rng.Normal());
    const Vec3 dr(rng.Normal(), rng.Normal(), rng.Normal());
    samples.push_back({100.0 + t, SE3(T.so3() * SO3::Exp(sigma_deg * kDeg * dr),
                                      T.translation() + sigma_m * dp)});
  }
  return samples;
}

RecordedMotionOptions Stretch(double start_s, double duration_s) {
  RecordedMotionOptions o;
  o.start_s = start_s;
  o.duration_s = duration_s;
  return o;
}

TEST(RecordedMotion, SmoothsMocapNoiseAndStaysOnTheTrueMotion) {
  // 100 Hz samples with 1 mm / 0.3° jitter: the smoothed curve is closer to the true motion than
  // the samples are (the low-pass removes most of the jitter, its own bias is small), and the
  // angular-rate spikes that differencing the raw samples gives are gone.
  const ContinuousTrajectory truth = TrueMotion();
  const Trajectory samples = Record(truth, 100.0, 1e-3, 0.3);
  const RecordedMotion m(samples, Stretch(1.0, 10.0), "synthetic");
  double se_p = 0, se_r = 0;
  int n = 0;
  for (double t = 0; t <= m.duration_s(); t += 0.01, ++n) {
    const SE3 T = m.T_rec_c(100.0 + 1.0 + t), G = truth.T_w_c(1.0 + t);
    se_p += (T.translation() - G.translation()).squaredNorm();
    se_r += std::pow((T.so3().Inverse() * G.so3()).Log().norm() / kDeg, 2);
  }
  const double rms_p = std::sqrt(se_p / n), rms_r = std::sqrt(se_r / n);
  // The samples' own RMS error: sqrt(3) · sigma.
  EXPECT_LT(rms_p, 0.6 * std::sqrt(3.0) * 1e-3) << rms_p;
  EXPECT_LT(rms_r, 0.6 * std::sqrt(3.0) * 0.3) << rms_r;
  const RateStats raw = RawAngularRate(samples, 101.0, 111.0, 0.0);
  const RateStats smooth = MeasureAngularRate(ContinuousTrajectory::FromCurve(
      std::make_shared<RecordedMotion>(samples, Stretch(1.0, 10.0), "synthetic")));
  const RateStats exact = MeasureAngularRate(TrueMotion());
  EXPECT_GT(raw.mean, 1.5 * exact.mean);  // the jitter differentiated at 100 Hz
  EXPECT_LT(smooth.max, 1.3 * exact.max);
  EXPECT_NEAR(smooth.mean, exact.mean, 0.15 * exact.mean);
}

TEST(RecordedMotion, DoesNotOvershootASuddenStop) {
  // Constant speed along x until t = 2 s, then still: an interpolating spline through the samples
  // overshoots the stop; the B-spline of bin averages stays within the samples' range.
  Trajectory samples;
  for (int i = 0; i <= 400; ++i) {
    const double t = i / 100.0;
    samples.push_back(
        {t, SE3(SO3::Exp(Vec3(0, std::min(t, 2.0), 0)), Vec3(std::min(t, 2.0), 0, 0))});
  }
  const RecordedMotion m(samples, Stretch(0.5, 3.0), "stop");
  for (double t = 0.5; t <= 3.5; t += 1e-3) {
    const SE3 T = m.T_rec_c(t);
    EXPECT_LE(T.translation().x(), 2.0 + 1e-12) << t;
    EXPECT_LE(T.so3().Log().y(), 2.0 + 1e-12) << t;
    EXPECT_GE(T.translation().x(), 0.0) << t;
  }
  // And it is the motion: on the straight parts the curve is the samples.
  EXPECT_NEAR(m.T_rec_c(1.0).translation().x(), 1.0, 1e-9);
  EXPECT_NEAR(m.T_rec_c(3.0).translation().x(), 2.0, 1e-9);
  EXPECT_NEAR(m.T_rec_c(1.0).so3().Log().y(), 1.0, 1e-9);
}

TEST(RecordedMotion, IsTwiceContinuouslyDifferentiable) {
  // The spline is a cubic between knots (every 1/30 s from t = 0 here): acceleration and
  // angular acceleration just before and just after each knot agree to within what the jerk
  // explains over the 0.2 ms between them. A C¹ interpolant (SLERP / linear, Catmull-Rom) jumps
  // there by about the acceleration itself.
  const RecordedMotion m(Record(TrueMotion(), 100.0, 1e-3, 0.3), Stretch(1.0, 4.0), "synthetic");
  const double h = 5e-5, eps = 1e-4;
  auto acc = [&](double t) {
    return Vec3((m.T_w_c(t + h).translation() - 2 * m.T_w_c(t).translation() +
                 m.T_w_c(t - h).translation()) /
                (h * h));
  };
  auto omega = [&](double t) {
    return Vec3((m.T_w_c(t - h).so3().Inverse() * m.T_w_c(t + h).so3()).Log() / (2 * h));
  };
  auto alpha = [&](double t) { return Vec3((omega(t + h) - omega(t - h)) / (2 * h)); };
  double max_acc = 0, max_alpha = 0, jump = 0, alpha_jump = 0;
  for (int i = 1; i * (1.0 / 30.0) < 3.9; ++i) {
    const double knot = i / 30.0;
    max_acc = std::max(max_acc, acc(knot + eps).norm());
    max_alpha = std::max(max_alpha, alpha(knot + eps).norm());
    jump = std::max(jump, (acc(knot + eps) - acc(knot - eps)).norm());
    alpha_jump = std::max(alpha_jump, (alpha(knot + eps) - alpha(knot - eps)).norm());
  }
  EXPECT_GT(max_acc, 0.5);
  EXPECT_GT(max_alpha, 5.0);
  EXPECT_LT(jump, 0.02 * max_acc) << jump << " vs " << max_acc;
  EXPECT_LT(alpha_jump, 0.02 * max_alpha) << alpha_jump << " vs " << max_alpha;
}

TEST(RecordedMotion, RefusesAStretchAcrossAGapAndNamesIt) {
  const Trajectory samples = Record(TrueMotion(), 100.0, 0.0, 0.0, 5.0, 5.3);
  try {
    RecordedMotion(samples, Stretch(3.0, 4.0), "rec.txt");
    FAIL() << "a stretch across the gap was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rec.txt"), std::string::npos) << what;
    EXPECT_NE(what.find("gap"), std::string::npos) << what;
    EXPECT_NE(what.find("from 5.000 s to 5.300 s"), std::string::npos) << what;
  }
  // A stretch that ends before the gap (with the smoothing's 2.5 bins), or starts after it, is
  // fine; a stretch whose smoothing reaches into the gap is not.
  EXPECT_NO_THROW(RecordedMotion(samples, Stretch(1.0, 3.9), "rec.txt"));
  EXPECT_NO_THROW(RecordedMotion(samples, Stretch(5.36, 3.0), "rec.txt"));
  EXPECT_THROW(RecordedMotion(samples, Stretch(1.0, 3.98), "rec.txt"), InputError);
  EXPECT_THROW(RecordedMotion(samples, Stretch(5.31, 3.0), "rec.txt"), InputError);
}

TEST(RecordedMotion, RefusesAStretchOutsideTheRecording) {
  const Trajectory samples = Record(TrueMotion(), 100.0, 0.0, 0.0);
  EXPECT_THROW(RecordedMotion(samples, Stretch(0.0, 2.0), "r"), InputError);  // needs 1.5 bins
  EXPECT_THROW(RecordedMotion(samples, Stretch(8.0, 5.0), "r"), InputError);  // past the end
  EXPECT_THROW(RecordedMotion(Trajectory(samples.begin(), samples.begin() + 1), {}, "r"),
               InputError);
  // Defaults: from the earliest start to the latest end.
  const RecordedMotion all(samples, {}, "r");
  EXPECT_NEAR(all.start_offset_s(), 1.5 / 30.0, 1e-12);
  EXPECT_NEAR(all.duration_s(), 12.0 - 4.0 / 30.0, 1e-9);
}

TEST(RecordedMotion, PlacementIsOneRigidMotionThatLevelsTheCameraAndCentresThePath) {
  const Trajectory samples = Record(TrueMotion(), 100.0, 0.0, 0.0);
  const RecordedMotion m(samples, Stretch(1.0, 8.0), "r");
  const Similarity& S = m.placement();
  EXPECT_EQ(S.scale, 1.0);
  Vec3 down = Vec3::Zero(), lo = Vec3::Constant(1e9), hi = Vec3::Constant(-1e9);
  for (double t = 0; t <= 8.0; t += 0.01) {
    const SE3 T_rec = m.T_rec_c(101.0 + t), T = m.T_w_c(t);
    EXPECT_LT((T.so3().Inverse() * (S.R * T_rec.so3())).Log().norm(), 1e-12);
    EXPECT_LT((T.translation() - (S.R * T_rec.translation() + S.t)).norm(), 1e-12);
    down += T.rotationMatrix().col(1);
    lo = lo.cwiseMin(T.translation());
    hi = hi.cwiseMax(T.translation());
  }
  // The mean camera down axis is the scene's +y; the path's box is centred and in PathBounds.
  EXPECT_GT(down.normalized().y(), 1.0 - 1e-6);
  Vec3 bmin, bmax;
  m.PathBounds(&bmin, &bmax);
  EXPECT_LT((0.5 * (bmin + bmax)).norm(), 1e-9);
  EXPECT_TRUE((lo.array() >= bmin.array() - 0.01).all() &&
              (hi.array() <= bmax.array() + 0.01).all());
}

TEST(RecordedMotion, RollingShutterRowsAreTheGlobalShutterRenderAtTheRowTime) {
  // A twin along a recorded motion in a room built around it: row r of the rolling-shutter frame
  // at t_k is row r of the global-shutter frame rendered at t_k + r t_r / H. Only pixels on
  // geometry edges may differ (their supersampling looks at the neighbouring rows' surfaces).
  auto m = std::make_shared<RecordedMotion>(Record(TrueMotion(), 100.0, 1e-3, 0.3),
                                            Stretch(1.0, 6.0), "r");
  SceneOptions so;
  so.layout = SceneLayout::kAroundPath;
  so.seed = 2;
  so.texels_per_m = 80.0;
  m->PathBounds(&so.path_min_w, &so.path_max_w);
  const ContinuousTrajectory traj = ContinuousTrajectory::FromCurve(m);
  const PinholeCamera cam = testing::SmallCamera(160, 120);
  const Renderer renderer(Scene::Build(so), cam, RenderOptions{});
  const double t_r = 0.03;
  for (double t_k : {0.5, 2.0, 4.5}) {
    const ImageF rs =
        renderer.RenderRollingShutter([&](double t) { return traj.T_w_c(t); }, t_k, t_r);
    const ImageF first_row_gs = renderer.RenderGlobalShutter(traj.T_w_c(t_k)).image;
    for (int r : {0, 37, 60, 119}) {
      const ImageF gs = renderer.RenderGlobalShutter(traj.T_w_c(t_k + r * t_r / cam.height)).image;
      double se = 0, moved = 0;
      for (int x = 0; x < cam.width; ++x) {
        se += std::pow(rs(x, r) - gs(x, r), 2);
        moved += std::pow(first_row_gs(x, r) - gs(x, r), 2);
      }
      EXPECT_LT(std::sqrt(se / cam.width), 1.0) << t_k << " row " << r;  // grey levels
      if (r > 30) {
        EXPECT_GT(moved, 10.0 * se) << "the camera moved during the readout";
      }
    }
  }
}

}  // namespace
}  // namespace rsslam::sim
