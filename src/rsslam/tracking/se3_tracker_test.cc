#include "rsslam/tracking/se3_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rsslam/testing/se3_support.h"
#include "rsslam/tracking/tracking_recovery.h"

namespace rsslam {
namespace {

using testing::kDeg;
using testing::Keyframe;
using testing::RandomMotion;
using testing::RenderFrame;
using testing::RotationErrorDeg;
using testing::SharedKeyframe;
using testing::TestRoom;
using testing::TranslationError;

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

// A sample of the convergence basin (all 200 in se3_tracker_basin_test, label e2e).
TEST(SE3TrackerTest, ConvergenceBasinSample) {
  int wrong_but_tracked = 0;
  EXPECT_GE(testing::BasinRun(60, &wrong_but_tracked), 57);
  EXPECT_EQ(wrong_but_tracked, 0);
}

// Gain 1.3 and offset 10: with the affine option the pose comes back as accurately as without
// a brightness change, and (a, b) are recovered.
TEST(SE3TrackerTest, AffineBrightnessChangeTracksWithOption) {
  const Keyframe& kf = SharedKeyframe();
  const SE3 T_kf_f_true(SO3::Exp(Vec3(-0.03, 0.05, 0.02)), Vec3(-0.05, 0.02, 0.04));
  TestRoom::View v = kf.room.Render(kf.cam, kf.T_w_kf * T_kf_f_true, 2);
  for (int y = 0; y < v.image.height(); ++y) {
    for (int x = 0; x < v.image.width(); ++x) v.image(x, y) = 1.3f * v.image(x, y) + 10.0f;
  }
  const TrackingFrame frame = TrackingFrame::Build(v.image, kf.cam, 5);
  const SE3 guess = T_kf_f_true * SE3(SO3::Exp(Vec3(0.02, 0.0, -0.01)), Vec3(0.01, 0.01, 0.0));
  SE3Tracker::Options o;
  o.estimate_affine = true;
  SE3Tracker tracker(o);
  const SE3TrackingResult r = tracker.Track(kf.ref, frame, guess);
  EXPECT_FALSE(r.lost) << ToString(r.loss);
  EXPECT_LT(TranslationError(r.T_kf_f, T_kf_f_true), 1e-3);
  EXPECT_LT(RotationErrorDeg(r.T_kf_f, T_kf_f_true), 0.05);
  // Resampling blur biases the gain low by a few percent (bright and dark texture extremes are
  // flattened by bilinear interpolation; g++ gives a = 1.245, clang 1.231, rounding moves the
  // pose by 0.1 mm); the brightness at the mean grey value is exact.
  EXPECT_GT(r.affine.a, 1.3 - 0.09);
  EXPECT_LT(r.affine.a, 1.3 + 0.02);
  EXPECT_NEAR(r.affine.a * 128.0 + r.affine.b, 1.3 * 128.0 + 10.0, 1.0);
  const SE3TrackingResult plain = SE3Tracker().Track(kf.ref, frame, guess);
  std::printf("affine on: %.3f mm %.4f deg (a %.4f b %.3f); off: %.3f mm %.4f deg lost %d (%s)\n",
              TranslationError(r.T_kf_f, T_kf_f_true) * 1e3,
              RotationErrorDeg(r.T_kf_f, T_kf_f_true), r.affine.a, r.affine.b,
              TranslationError(plain.T_kf_f, T_kf_f_true) * 1e3,
              RotationErrorDeg(plain.T_kf_f, T_kf_f_true), plain.lost, ToString(plain.loss));
}

void ExpectLostCleanly(const SE3TrackingResult& r, const char* what) {
  EXPECT_TRUE(r.lost) << what;
  EXPECT_NE(r.loss, TrackingLoss::kNone) << what;
  EXPECT_TRUE(r.T_kf_f.translation().allFinite()) << what;
  EXPECT_TRUE(r.T_kf_f.so3().quaternion().coeffs().allFinite()) << what;
  EXPECT_FALSE(std::isnan(r.good_fraction)) << what;
  EXPECT_FALSE(std::isnan(r.final_cost)) << what;
  std::printf("%s: lost (%s), good %d bad %d, residual/contrast %.3f\n", what, ToString(r.loss),
              r.good, r.bad, r.residual_to_contrast);
}

// Invalid pixels (NaN, as a rectified image has outside its source) drop the residuals that
// sample them; the rest still tracks to within 1 mm / 0.05° and nothing non-finite leaks into
// the normal equations.
TEST(SE3TrackerTest, InvalidFramePixelsAreDropped) {
  const Keyframe& kf = SharedKeyframe();
  std::mt19937 rng(5);
  const SE3 T_kf_f_true = RandomMotion(&rng, 0.03, 0.06, 3 * kDeg, 6 * kDeg);
  const SE3 guess = T_kf_f_true * RandomMotion(&rng, 0.01, 0.01, 1 * kDeg, 1 * kDeg);
  const TestRoom::View v = kf.room.Render(kf.cam, kf.T_w_kf * T_kf_f_true, 2);
  // Level 0: a band of a quarter of the width and one invalid pixel in every 101 elsewhere.
  ImageF holed = v.image;
  // Whole pyramid (2×2 averages spread NaN, so scattered holes would cover the coarse
  // levels): the band only.
  ImageF band = v.image;
  for (int y = 0; y < holed.height(); ++y) {
    for (int x = 0; x < holed.width(); ++x) {
      if (x < holed.width() / 4) band(x, y) = NAN;
      if (x < holed.width() / 4 || (x + 3 * y) % 101 == 0) holed(x, y) = NAN;
    }
  }
  const TrackingFrame clean = TrackingFrame::Build(v.image, kf.cam, 5);
  const TrackingFrame invalid = TrackingFrame::Build(holed, kf.cam, 1);
  for (const bool avx2 : {false, true}) {  // both evaluation kernels (AVX2 where the CPU has it)
    SE3Tracker::Options o;
    o.allow_avx2 = avx2;
    const SE3Tracker kernel(o);
    const SE3Tracker::NormalEquations ne_clean =
        kernel.Evaluate(kf.ref.level(0), clean.level(0), T_kf_f_true.Inverse(), {});
    const SE3Tracker::NormalEquations ne =
        kernel.Evaluate(kf.ref.level(0), invalid.level(0), T_kf_f_true.Inverse(), {});
    EXPECT_TRUE(ne.H.allFinite() && ne.g.allFinite() && std::isfinite(ne.cost_sum)) << avx2;
    EXPECT_GT(ne.num_residuals, 100);
    EXPECT_LT(ne.num_residuals, ne_clean.num_residuals * 0.9);
    EXPECT_EQ(ne.good + ne.bad, ne.num_residuals);
  }

  SE3Tracker tracker;

  const SE3TrackingResult r = tracker.Track(kf.ref, TrackingFrame::Build(band, kf.cam, 5), guess);
  EXPECT_FALSE(r.lost) << ToString(r.loss);
  EXPECT_LT(TranslationError(r.T_kf_f, T_kf_f_true), 1e-3);
  EXPECT_LT(RotationErrorDeg(r.T_kf_f, T_kf_f_true), 0.05);
  EXPECT_LT(r.point_usage, 0.9);
  EXPECT_TRUE(r.hessian.allFinite());
  EXPECT_TRUE(std::isfinite(r.final_cost) && std::isfinite(r.residual_to_contrast));
}

TEST(SE3TrackerTest, BlackConstantAndUnrelatedFramesAreLost) {
  const Keyframe& kf = SharedKeyframe();
  for (const bool affine : {false, true}) {
    SE3Tracker::Options o;
    o.estimate_affine = affine;
    SE3Tracker tracker(o);
    const ImageF black(kf.cam.width, kf.cam.height, 0.0f);
    ExpectLostCleanly(tracker.Track(kf.ref, TrackingFrame::Build(black, kf.cam, 5), SE3()),
                      "black");
    const ImageF grey(kf.cam.width, kf.cam.height, 128.0f);
    ExpectLostCleanly(tracker.Track(kf.ref, TrackingFrame::Build(grey, kf.cam, 5), SE3()),
                      "constant");
    // Another room texture seen from the keyframe's own pose.
    const TestRoom other(1);
    const ImageF unrelated = other.Render(kf.cam, kf.T_w_kf, 1).image;
    ExpectLostCleanly(tracker.Track(kf.ref, TrackingFrame::Build(unrelated, kf.cam, 5), SE3()),
                      "unrelated texture");
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(0.0f, 255.0f);
    ImageF noise(kf.cam.width, kf.cam.height);
    for (int y = 0; y < noise.height(); ++y) {
      for (int x = 0; x < noise.width(); ++x) noise(x, y) = u(rng);
    }
    ExpectLostCleanly(tracker.Track(kf.ref, TrackingFrame::Build(noise, kf.cam, 5), SE3()),
                      "noise");
  }
}

}  // namespace
}  // namespace rsslam
