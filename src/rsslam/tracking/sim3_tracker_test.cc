#include "rsslam/tracking/sim3_tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Eigenvalues>

#include "rsslam/testing/se3_support.h"

namespace rsslam {
namespace {

using testing::kDeg;

// The current keyframe's map in its own scale: points scaled by `lambda` (idepth / λ).
DepthMap ScaledDepth(const DepthMap& metric, double lambda) {
  DepthMap d = metric;
  for (size_t i = 0; i < d.idepth.size(); ++i) {
    d.idepth[i] = static_cast<float>(d.idepth[i] / lambda);
    d.idepth_var[i] = static_cast<float>(d.idepth_var[i] / (lambda * lambda));
  }
  return d;
}

struct CurrentKeyframe {
  SE3 T_ref_cur;
  TrackingFrame image;
  DepthMap metric_depth;
};

const CurrentKeyframe& SharedCurrent() {
  static const CurrentKeyframe* cur = [] {
    const testing::Keyframe& ref = testing::SharedKeyframe();
    auto* c = new CurrentKeyframe;
    c->T_ref_cur = SE3(SO3::Exp(Vec3(0.03, -0.05, 0.02)), Vec3(0.08, 0.02, -0.05));
    const testing::TestRoom::View v = ref.room.Render(ref.cam, ref.T_w_kf * c->T_ref_cur, 2);
    c->image = TrackingFrame::Build(v.image, ref.cam, 5);
    c->metric_depth = testing::SemiDenseDepth(v.image, v.depth, 6.0f);
    return c;
  }();
  return *cur;
}

// A known scale change between the two maps (0.5–2) is recovered within 0.5%, from a guess that
// knows neither the scale nor the exact motion.
TEST(Sim3TrackerTest, RecoversScaleChange) {
  const testing::Keyframe& ref = testing::SharedKeyframe();
  const CurrentKeyframe& cur = SharedCurrent();
  Sim3Tracker tracker;
  for (const double lambda : {0.5, 0.8, 1.25, 2.0}) {
    const DepthPyramid depth = DepthPyramid::Build(ScaledDepth(cur.metric_depth, lambda), 5);
    const SE3 off(SO3::Exp(Vec3(0.01, 0.01, -0.01)), Vec3(0.01, -0.01, 0.01));
    const Sim3 guess(cur.T_ref_cur * off);  // scale 1
    const Sim3TrackingResult r = tracker.Track(ref.ref, cur.image, depth, guess);
    const double s_true = 1.0 / lambda;
    const SE3 T_est(r.S_ref_cur.so3(), r.S_ref_cur.translation());
    std::printf("lambda %.2f: scale %.5f (true %.5f), err %.3f mm %.4f deg, %d+%d residuals\n",
                lambda, r.S_ref_cur.scale(), s_true,
                testing::TranslationError(T_est, cur.T_ref_cur) * 1e3,
                testing::RotationErrorDeg(T_est, cur.T_ref_cur), r.photometric_residuals,
                r.depth_residuals);
    EXPECT_FALSE(r.lost) << ToString(r.loss);
    EXPECT_NEAR(r.S_ref_cur.scale() / s_true, 1.0, 0.005) << "lambda " << lambda;
    EXPECT_LT(testing::TranslationError(T_est, cur.T_ref_cur), 2e-3);
    EXPECT_LT(testing::RotationErrorDeg(T_est, cur.T_ref_cur), 0.1);
  }
}

// The information matrix is the cost's curvature in the stated coordinates (left perturbation
// of S_ref_cur): ½ εᵀ I ε predicts the cost increase of a small perturbation.
TEST(Sim3TrackerTest, InformationMatchesCostCurvature) {
  const testing::Keyframe& ref = testing::SharedKeyframe();
  const CurrentKeyframe& cur = SharedCurrent();
  const DepthPyramid depth = DepthPyramid::Build(ScaledDepth(cur.metric_depth, 2.5), 5);
  Sim3Tracker tracker;
  const Sim3TrackingResult r = tracker.Track(ref.ref, cur.image, depth, Sim3(cur.T_ref_cur));
  ASSERT_FALSE(r.lost);
  const Mat7& info = r.information;
  EXPECT_LT((info - info.transpose()).norm(), 1e-9 * info.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat7>(info).eigenvalues().minCoeff(), 0.0);
  const int lvl = tracker.options().schedule.finest_level;
  auto cost = [&](const Sim3& S_ref_cur) {
    return tracker
        .Evaluate(ref.ref.level(lvl), cur.image.level(lvl), depth.levels[lvl], S_ref_cur.Inverse())
        .cost_sum;
  };
  const double c0 = cost(r.S_ref_cur);
  // Along each axis of ε (the scale change 1/2.5 makes a wrongly transported matrix miss the
  // translation axes by ~s² = 0.16).
  for (int k = 0; k < 7; ++k) {
    Vec7 eps = Vec7::Zero();
    // Sized so the predicted increase (100) dwarfs the cost's jitter from points entering and
    // leaving the image and the depth map's support, yet stays near the quadratic region.
    eps(k) = std::sqrt(200.0 / info(k, k));
    const double predicted = 0.5 * eps.dot(info * eps);
    const double actual = 0.5 * (cost(Sim3::Exp(eps) * r.S_ref_cur) +
                                 cost(Sim3::Exp(-eps) * r.S_ref_cur)) - c0;
    const Mat7 Ad = r.S_ref_cur.Adjoint();  // undoes the transport
    std::printf("axis %d: predicted %.2f actual %.2f (untransported %.2f)\n", k, predicted,
                actual, 0.5 * eps.dot(Ad.transpose() * info * Ad * eps));
    // Gauss–Newton drops the second-order and variance-derivative terms and the bilinear
    // interpolant's kinks: it under-predicts the curvature somewhat (measured 1.0–1.6×).
    EXPECT_GT(actual, 0.8 * predicted) << "axis " << k;
    EXPECT_LT(actual, 2.0 * predicted) << "axis " << k;
  }
}

TEST(Sim3TrackerTest, UnrelatedKeyframeIsLost) {
  const testing::Keyframe& ref = testing::SharedKeyframe();
  const CurrentKeyframe& cur = SharedCurrent();
  const testing::TestRoom other(1);
  const testing::TestRoom::View v = other.Render(ref.cam, ref.T_w_kf * cur.T_ref_cur, 1);
  const TrackingFrame image = TrackingFrame::Build(v.image, ref.cam, 5);
  const DepthPyramid depth = DepthPyramid::Build(cur.metric_depth, 5);
  const Sim3TrackingResult r = Sim3Tracker().Track(ref.ref, image, depth, Sim3(cur.T_ref_cur));
  EXPECT_TRUE(r.lost);
  EXPECT_TRUE(std::isfinite(r.S_ref_cur.scale()));
}

}  // namespace
}  // namespace rsslam
