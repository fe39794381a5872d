#include "rsslam/tracking/se3_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rsslam/tracking/tracking_recovery.h"

#include "rsslam/tracking/test_scene.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_reference.h"

namespace rsslam {
namespace {

using testing::TestRoom;

constexpr double kDeg = M_PI / 180.0;

struct Keyframe {
  PinholeCamera cam = testing::TestCamera();
  TestRoom room;
  SE3 T_w_kf;
  TestRoom::View view;
  DepthMap depth;
  TrackingReference ref;
};

const Keyframe& SharedKeyframe() {
  static const Keyframe* kf = [] {
    auto* k = new Keyframe;
    k->T_w_kf = SE3(SO3::Exp(Vec3(0.02, -0.05, 0.01)), Vec3(0.1, -0.05, 0.2));
    k->view = k->room.Render(k->cam, k->T_w_kf);
    k->depth = testing::SemiDenseDepth(k->view.image, k->view.depth, 6.0f);
    k->ref = TrackingReference::Build(k->view.image, k->depth, k->cam);
    return k;
  }();
  return *kf;
}

// A random rigid motion with translation in [t_min, t_max] and rotation angle in [r_min, r_max].
SE3 RandomMotion(std::mt19937* rng, double t_min, double t_max, double r_min, double r_max) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Vec3 td = Vec3(n(*rng), n(*rng), n(*rng)).normalized();
  const Vec3 rd = Vec3(n(*rng), n(*rng), n(*rng)).normalized();
  const double tm = t_min + (t_max - t_min) * u(*rng);
  const double rm = r_min + (r_max - r_min) * u(*rng);
  return SE3(SO3::Exp(rm * rd), tm * td);
}

double TranslationError(const SE3& a, const SE3& b) {
  return (a.translation() - b.translation()).norm();
}
double RotationErrorDeg(const SE3& a, const SE3& b) {
  return (a.so3() * b.so3().Inverse()).Log().norm() / kDeg;
}

TrackingFrame RenderFrame(const Keyframe& kf, const SE3& T_kf_f, int supersample = 2) {
  const TestRoom::View v = kf.room.Render(kf.cam, kf.T_w_kf * T_kf_f, supersample);
  return TrackingFrame::Build(v.image, kf.cam, 5);
}

void PrintLevels(const SE3TrackingResult& r) {
  for (const auto& s : r.levels) {
    std::printf("   level %d: its %d evals %d n %d cost %.4f -> %.4f\n", s.level, s.iterations,
                s.evaluations, s.num_residuals, s.initial_cost, s.final_cost);
  }
}

// Motions of 3–10 cm and 3–10°, tracked from a guess off by 2 cm and 2° (a motion model's
// error): the pose comes back within 1 mm and 0.05°.
TEST(SE3TrackerTest, RecoversMotionWithinOneMillimetre) {
  const Keyframe& kf = SharedKeyframe();
  ASSERT_GT(kf.ref.level(0).num_points, 5000);
  std::mt19937 rng(11);
  SE3Tracker tracker;
  double worst_t = 0, worst_r = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const SE3 T_kf_f_true = RandomMotion(&rng, 0.03, 0.10, 3 * kDeg, 10 * kDeg);
    const SE3 guess = T_kf_f_true * RandomMotion(&rng, 0.02, 0.02, 2 * kDeg, 2 * kDeg);
    const SE3TrackingResult r = tracker.Track(kf.ref, RenderFrame(kf, T_kf_f_true), guess);
    const double et = TranslationError(r.T_kf_f, T_kf_f_true);
    const double er = RotationErrorDeg(r.T_kf_f, T_kf_f_true);
    worst_t = std::max(worst_t, et);
    worst_r = std::max(worst_r, er);
    EXPECT_FALSE(r.lost) << ToString(r.loss);
    EXPECT_LT(et, 1e-3) << "trial " << trial;
    EXPECT_LT(er, 0.05) << "trial " << trial;
    EXPECT_GT(r.good_fraction, 0.95);
    if (et > 1e-3 || er > 0.05) PrintLevels(r);
  }
  std::printf("worst error over 6 motions: %.3f mm, %.4f deg\n", worst_t * 1e3, worst_r);
}

// From a zero-motion guess, large rotations need the alternative guesses.
TEST(SE3TrackerTest, RecoveryHelperFindsLargeMotionFromZeroGuess) {
  const Keyframe& kf = SharedKeyframe();
  std::mt19937 rng(11);
  SE3Tracker tracker;
  int recovered_by_alternatives = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const SE3 T_kf_f_true = RandomMotion(&rng, 0.03, 0.10, 3 * kDeg, 10 * kDeg);
    const RecoveryOutcome out = TrackWithRecovery(tracker, kf.ref, RenderFrame(kf, T_kf_f_true),
                                                  SE3(), SE3(), {}, RecoveryOptions());
    EXPECT_FALSE(out.result.lost) << "trial " << trial << ": " << ToString(out.result.loss);
    EXPECT_LT(TranslationError(out.result.T_kf_f, T_kf_f_true), 1e-3) << "trial " << trial;
    EXPECT_LT(RotationErrorDeg(out.result.T_kf_f, T_kf_f_true), 0.05) << "trial " << trial;
    recovered_by_alternatives += out.guess_index > 0 ? 1 : 0;
  }
  std::printf("%d of 6 needed an alternative guess\n", recovered_by_alternatives);
}

int BasinRun(int num_perturbations) {
  const Keyframe& kf = SharedKeyframe();
  const SE3 T_kf_f_true(SO3::Exp(Vec3(0.02, -0.04, 0.03)), Vec3(0.04, -0.02, 0.03));
  const TrackingFrame frame = RenderFrame(kf, T_kf_f_true);
  std::mt19937 rng(5);
  SE3Tracker tracker;
  int converged = 0;
  for (int i = 0; i < num_perturbations; ++i) {
    const SE3 guess = T_kf_f_true * RandomMotion(&rng, 0.0, 0.05, 0.0, 5 * kDeg);
    const SE3TrackingResult r = tracker.Track(kf.ref, frame, guess);
    const bool ok = TranslationError(r.T_kf_f, T_kf_f_true) < 2e-3 &&
                    RotationErrorDeg(r.T_kf_f, T_kf_f_true) < 0.1;
    converged += ok ? 1 : 0;
    // A wrong pose must not be reported as tracked.
    if (!ok) {
      EXPECT_TRUE(r.lost) << "perturbation " << i;
    }
  }
  std::printf("basin: %d of %d perturbations converged\n", converged, num_perturbations);
  return converged;
}

TEST(SE3TrackerTest, ConvergenceBasinSample) { EXPECT_GE(BasinRun(60), 57); }

}  // namespace
}  // namespace rsslam
