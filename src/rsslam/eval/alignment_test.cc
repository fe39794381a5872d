#include "rsslam/eval/alignment.h"

#include <gtest/gtest.h>

#include <random>

#include "rsslam/util/error.h"

namespace rsslam::eval {
namespace {

std::vector<Vec3> RandomPoints(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, 3.0);
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) p.emplace_back(g(rng), g(rng), 0.3 * g(rng));
  return p;
}

TEST(AlignHorn, RecoversAKnownSim3Exactly) {
  for (double angle : {0.3, 2.0, 3.1}) {  // 3.1 rad: close to a half turn
    const Sim3 S_true(SO3::Exp(angle * Vec3(0.2, -0.7, 0.4).normalized()), 2.7,
                      Vec3(10.0, -4.0, 1.5));
    const std::vector<Vec3> est = RandomPoints(30, 3);
    std::vector<Vec3> ref;
    for (const Vec3& p : est) ref.push_back(S_true * p);
    const Sim3 S = AlignPositionsHorn(est, ref, /*with_scale=*/true);
    EXPECT_NEAR(S.scale(), 2.7, 1e-12);
    EXPECT_LT((S.rotationMatrix() - S_true.rotationMatrix()).norm(), 1e-12);
    EXPECT_LT((S.translation() - S_true.translation()).norm(), 1e-10);
    for (size_t k = 0; k < est.size(); ++k) EXPECT_LT((S * est[k] - ref[k]).norm(), 1e-9);
  }
}

TEST(AlignHorn, SE3KeepsUnitScale) {
  const SE3 T_true(SO3::Exp(Vec3(0.1, 0.2, -0.3)), Vec3(1, 2, 3));
  const std::vector<Vec3> est = RandomPoints(10, 5);
  std::vector<Vec3> ref;
  for (const Vec3& p : est) ref.push_back(T_true * p);
  const Sim3 S = AlignPositionsHorn(est, ref, /*with_scale=*/false);
  EXPECT_EQ(S.scale(), 1.0);
  EXPECT_LT((S.rotationMatrix() - T_true.rotationMatrix()).norm(), 1e-12);
  EXPECT_LT((S.translation() - T_true.translation()).norm(), 1e-12);
}

TEST(AlignHorn, ScaleIsTheLeastSquaresOneWithNoise) {
  // With noise the optimal scale for the fitted R satisfies ∂/∂s Σ|y − sRx − t|² = 0, i.e. the
  // residuals are orthogonal to the centred, rotated estimate. eq. 3.13 as printed would not be.
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.05);
  const std::vector<Vec3> est = RandomPoints(40, 9);
  const Sim3 S_true(SO3::Exp(Vec3(0.4, 0.1, 0.2)), 0.5, Vec3(1, 1, 1));
  std::vector<Vec3> ref;
  for (const Vec3& p : est) ref.push_back(S_true * p + Vec3(noise(rng), noise(rng), noise(rng)));
  const Sim3 S = AlignPositionsHorn(est, ref, true);
  Vec3 x0 = Vec3::Zero();
  for (const Vec3& p : est) x0 += p / static_cast<double>(est.size());
  double grad = 0.0;
  for (size_t k = 0; k < est.size(); ++k) {
    grad += (ref[k] - S * est[k]).dot(S.so3() * (est[k] - x0));
  }
  EXPECT_NEAR(grad, 0.0, 1e-10);
  EXPECT_NEAR(S.scale(), 0.5, 0.01);
}

TEST(AlignHorn, RejectsTooFewAndCollinearPointsNamingTheFile) {
  const std::vector<Vec3> two{Vec3(0, 0, 0), Vec3(1, 0, 0)};
  try {
    AlignPositionsHorn(two, two, true, "est.txt", "gt.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "est.txt");
    EXPECT_NE(std::string(e.what()).find("at least 3"), std::string::npos);
  }
  std::vector<Vec3> line, spread = RandomPoints(5, 1);
  for (int k = 0; k < 5; ++k) line.push_back(Vec3(1, 2, 3) + k * Vec3(0.3, -0.1, 0.2));
  try {
    AlignPositionsHorn(line, spread, true, "est.txt", "gt.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "est.txt");
    EXPECT_NE(std::string(e.what()).find("one line"), std::string::npos);
  }
  try {
    AlignPositionsHorn(spread, line, false, "est.txt", "gt.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "gt.txt");
  }
}

TEST(AlignTrajectories, FirstFrameAndNone) {
  std::vector<SE3> est, ref;
  const SE3 T(SO3::Exp(Vec3(0, 0, 1.0)), Vec3(5, 0, 0));
  for (int k = 0; k < 4; ++k) {
    est.emplace_back(SO3::Exp(Vec3(0.1 * k, 0, 0)), Vec3(k, k * k, 0));
    ref.push_back(T * est.back());
  }
  const Sim3 S = AlignTrajectories(AlignmentKind::kFirstFrame, est, ref);
  EXPECT_LT((S.matrix() - Sim3(T).matrix()).norm(), 1e-12);
  EXPECT_TRUE(AlignTrajectories(AlignmentKind::kNone, est, ref).matrix().isIdentity(0.0));
}

}  // namespace
}  // namespace rsslam::eval
