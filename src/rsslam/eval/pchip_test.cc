#include "rsslam/eval/pchip.h"

#include <gtest/gtest.h>

#include <random>

#include "rsslam/eval/resample.h"

namespace rsslam::eval {
namespace {

// x = [0 1 3 4], y = [0 2 3 7]: h = [1 2 1], secants m = [2 0.5 4].
//   d1 = (w1 + w2) / (w1/m0 + w2/m1), w1 = 2·2 + 1 = 5, w2 = 2 + 2·1 = 4  -> 9 / 10.5 = 6/7
//   d2: w1 = 2·1 + 2 = 4, w2 = 1 + 2·2 = 5                              -> 9 / 9.25 = 36/37
//   d0 = ((2h0 + h1) m0 − h0 m1) / (h0 + h1) = (8 − 0.5) / 3 = 2.5
//   d3 = ((2h2 + h1) m2 − h2 m1) / (h2 + h1) = (16 − 0.5) / 3 = 31/6
TEST(Pchip, SlopesMatchHandComputedFritschCarlson) {
  const std::vector<double> d = PchipSlopes({0, 1, 3, 4}, {0, 2, 3, 7});
  ASSERT_EQ(d.size(), 4u);
  EXPECT_NEAR(d[0], 2.5, 1e-15);
  EXPECT_NEAR(d[1], 6.0 / 7.0, 1e-15);
  EXPECT_NEAR(d[2], 36.0 / 37.0, 1e-15);
  EXPECT_NEAR(d[3], 31.0 / 6.0, 1e-14);
}

TEST(Pchip, ValuesMatchHandComputedHermite) {
  const Pchip p({0, 1, 3, 4}, {0, 2, 3, 7});
  // Knots are reproduced.
  EXPECT_DOUBLE_EQ(p(0), 0);
  EXPECT_DOUBLE_EQ(p(1), 2);
  EXPECT_DOUBLE_EQ(p(3), 3);
  EXPECT_DOUBLE_EQ(p(4), 7);
  // Mid-interval, s = 1/2: y = (y_k + y_k1)/2 + h (d_k − d_k1)/8.
  EXPECT_NEAR(p(0.5), 1.0 + (2.5 - 6.0 / 7.0) / 8.0, 1e-15);
  EXPECT_NEAR(p(2.0), 2.5 + 2.0 * (6.0 / 7.0 - 36.0 / 37.0) / 8.0, 1e-15);
}

TEST(Pchip, EndSlopeRulesAsScipy) {
  // Sign of the three-point estimate differs from m0: end slope 0.
  EXPECT_EQ(PchipSlopes({0, 1, 2}, {0, 1, 5})[0], 0.0);  // (3·1 − 4)/2 < 0
  // m0, m1 of different sign and |d| > 3|m0|: clamped to 3 m0.  d = (2.1 + 10)/1.1 = 11.
  EXPECT_DOUBLE_EQ(PchipSlopes({0, 1, 1.1}, {0, 1, 0})[0], 3.0);
  // Local extremum: interior slope 0; different signs but |d| = 2 ≤ 3: kept.
  const std::vector<double> d = PchipSlopes({0, 1, 2}, {0, 1, 0});
  EXPECT_EQ(d[1], 0.0);
  EXPECT_DOUBLE_EQ(d[0], 2.0);
  EXPECT_DOUBLE_EQ(d[2], -2.0);
  // Two knots: the straight line.
  const Pchip line({1, 3}, {2, 6});
  EXPECT_DOUBLE_EQ(line(2.5), 5.0);
}

TEST(Pchip, MonotoneDataGiveMonotoneInterpolantWithoutOvershoot) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> step(0.01, 2.0), rise(0.0, 3.0);
  std::vector<double> x{0}, y{0};
  for (int i = 0; i < 40; ++i) {
    x.push_back(x.back() + step(rng));
    // Flat runs and jumps: where a plain cubic spline overshoots.
    y.push_back(y.back() + (i % 5 == 0 ? 0.0 : rise(rng) * rise(rng)));
  }
  const Pchip p(x, y);
  for (size_t k = 0; k + 1 < x.size(); ++k) {
    double prev = y[k];
    for (int s = 1; s <= 50; ++s) {
      const double v = p(x[k] + (x[k + 1] - x[k]) * s / 50.0);
      EXPECT_GE(v, prev - 1e-12) << "k=" << k << " s=" << s;
      EXPECT_LE(v, y[k + 1] + 1e-12);
      prev = v;
    }
  }
}

TEST(Resample, PositionsByPchipRotationsBySlerpAndNoExtrapolation) {
  Trajectory est;
  const std::vector<double> keys{0, 1, 3, 4};
  const std::vector<double> ys{0, 2, 3, 7};
  for (size_t i = 0; i < keys.size(); ++i) {
    StampedPose p;
    p.t = keys[i];
    p.T_w_c = SE3(SO3::Exp(Vec3(0, 0, 0.2 * static_cast<double>(i))), Vec3(keys[i], ys[i], -1));
    est.push_back(p);
  }
  const ResampledTrajectory r = ResampleAt(keys, est, {-0.5, 0.5, 2.0, 4.0, 4.5});
  EXPECT_EQ(r.dropped, 2u);
  ASSERT_EQ(r.query, (std::vector<size_t>{1, 2, 3}));
  const Pchip py({0, 1, 3, 4}, {0, 2, 3, 7});
  EXPECT_NEAR(r.T_w_c[0].translation().y(), py(0.5), 1e-15);
  EXPECT_NEAR(r.T_w_c[1].translation().y(), py(2.0), 1e-15);
  EXPECT_NEAR(r.T_w_c[0].translation().z(), -1.0, 1e-15);
  // SLERP half-way between 0.2 and 0.4 rad about z at key 2.
  EXPECT_NEAR(r.T_w_c[1].so3().Log().z(), 0.3, 1e-12);
  EXPECT_NEAR(r.T_w_c[2].so3().Log().z(), 0.6, 1e-12);
}

}  // namespace
}  // namespace rsslam::eval
