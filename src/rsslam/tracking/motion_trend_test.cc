// The fitted acceleration (motion_trend.h) and the motion prior's target built from it
// (rs_projection.h, FittedTrendVelocity): exact under constant acceleration, a residual that
// flags poses which do not follow one smooth motion, and a target whose dependence on the frame's
// own pose is that of the mean velocity since the anchor (the two-anchor trend amplifies it).
#include "rsslam/tracking/motion_trend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "rsslam/tracking/rs_projection.h"

namespace rsslam {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Rotation about a fixed axis at constant angular acceleration, the centre at constant
// acceleration in another direction (keyframe coordinates, keyframe units).
struct ConstantAcceleration {
  Vec3 axis = Vec3(0.3, -0.8, 0.5).normalized();
  double w0 = 1.2, alpha = 30.0;                               // rad/s, rad/s²
  Vec3 v0 = Vec3(0.4, 0.1, -0.2), acc = Vec3(-3.0, 5.0, 2.0);  // units/s, units/s²
  SE3 T_kf_0 = SE3(SO3::Exp(Vec3(0.1, 0.2, -0.3)), Vec3(0.5, -0.2, 1.0));
  SE3 T_kf_c(double t) const {
    return SE3(T_kf_0.so3() * SO3::Exp((w0 * t + 0.5 * alpha * t * t) * axis),
               T_kf_0.translation() + v0 * t + 0.5 * acc * t * t);
  }
  // The mean velocity over [t, t + t_r] in the first-row camera (the tracker's ν).
  Vec6 ReadoutVelocity(double t, double t_r) const {
    const SE3 T_0 = T_kf_c(t), T_1 = T_kf_c(t + t_r);
    Vec6 nu;
    nu.head<3>() = T_0.so3().Inverse() * Vec3(T_1.translation() - T_0.translation()) / t_r;
    nu.tail<3>() = (T_0.so3().Inverse() * T_1.so3()).Log() / t_r;
    return nu;
  }
};

void Frames(const ConstantAcceleration& m, double t_f, int n, double dt, std::vector<double>* t_s,
            std::vector<SE3>* T_kf_c) {
  for (int k = n; k >= 1; --k) {
    t_s->push_back(t_f - k * dt);
    T_kf_c->push_back(m.T_kf_c(t_f - k * dt));
  }
}

// Six frames of a constant acceleration: the fit recovers the acceleration in the latest frame's
// camera with no residual, and the target built from it is the readout's mean velocity (the
// mean since the anchor alone lags by α (Δt + t_r) / 2).
TEST(MotionTrendTest, FitAndTargetAreExactForConstantAcceleration) {
  const ConstantAcceleration m;
  const double dt = 1.0 / 30.0, t_f = 0.4, t_r = 0.03, dt_a = 3 * dt;
  std::vector<double> t_s;
  std::vector<SE3> T_kf_c;
  Frames(m, t_f, 6, dt, &t_s, &T_kf_c);
  const std::optional<MotionAcceleration> fit = FitAcceleration(t_s, T_kf_c);
  ASSERT_TRUE(fit.has_value());
  EXPECT_LT(fit->rms_rotation_rad, 1e-12);
  const SO3 R_p_kf = T_kf_c.back().so3().Inverse();
  EXPECT_LT((fit->accel_p.head<3>() - R_p_kf * m.acc).norm(), 1e-8 * m.acc.norm());
  EXPECT_LT((fit->accel_p.tail<3>() - m.alpha * m.axis).norm(), 1e-8 * m.alpha);

  const SE3 T_a_kf = m.T_kf_c(t_f - dt_a).Inverse(), T_f_kf = m.T_kf_c(t_f).Inverse();
  const Vec6 nu_readout = m.ReadoutVelocity(t_f, t_r);
  const AnchoredVelocity target =
      FittedTrendVelocity(T_a_kf, dt_a, fit->accel_p, fit->R_kf_p, 0.5 * t_r, 1.0, T_f_kf);
  EXPECT_LT((target.nu - nu_readout).norm(), 1e-8 * nu_readout.norm());
  const Vec6 mean = VelocityFromAnchor(T_a_kf, dt_a, T_f_kf).nu;
  EXPECT_GT((mean.tail<3>() - nu_readout.tail<3>()).norm(), 0.9 * m.alpha * 0.5 * (dt_a + t_r));
  // Gain 0 is the mean.
  const AnchoredVelocity off =
      FittedTrendVelocity(T_a_kf, dt_a, fit->accel_p, fit->R_kf_p, 0.5 * t_r, 0.0, T_f_kf);
  EXPECT_LT((off.nu - mean).norm(), 1e-12);
}

// One frame off the smooth motion by 1° (a relocalised or badly tracked frame) gives a residual
// far above that of tracking noise at the level of the simulator's smooth stretches (0.05° per
// frame: ~3e-4 rad RMS); the system then falls back to the mean
// (RollingShutterOptions::aware_motion_trend_fit_max_rms_rad). Too few frames or no time span:
// no fit.
TEST(MotionTrendTest, ResidualFlagsAFrameOffTheMotionAndDegenerateInputsGiveNoFit) {
  const ConstantAcceleration m;
  const double dt = 1.0 / 30.0;
  std::vector<double> t_s;
  std::vector<SE3> T_kf_c;
  Frames(m, 0.4, 6, dt, &t_s, &T_kf_c);
  std::vector<SE3> jumped = T_kf_c;
  jumped[3] = SE3(jumped[3].so3() * SO3::Exp(Vec3(1.0 * kDeg, 0, 0)), jumped[3].translation());
  const std::optional<MotionAcceleration> bad = FitAcceleration(t_s, jumped);
  ASSERT_TRUE(bad.has_value());
  EXPECT_GT(bad->rms_rotation_rad, 0.003);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.05 * kDeg / std::sqrt(3.0));
  std::vector<SE3> noisy = T_kf_c;
  for (SE3& T : noisy) T = SE3(T.so3() * SO3::Exp(Vec3(n(rng), n(rng), n(rng))), T.translation());
  const std::optional<MotionAcceleration> ok = FitAcceleration(t_s, noisy);
  ASSERT_TRUE(ok.has_value());
  EXPECT_LT(ok->rms_rotation_rad, 0.001);

  EXPECT_FALSE(FitAcceleration({t_s.begin(), t_s.begin() + 3}, {T_kf_c.begin(), T_kf_c.begin() + 3})
                   .has_value());
  EXPECT_FALSE(FitAcceleration(std::vector<double>(6, 0.2), T_kf_c).has_value());
  EXPECT_FALSE(FitAcceleration(t_s, {T_kf_c.begin(), T_kf_c.begin() + 5}).has_value());
}

// The derivative with respect to the frame's pose matches central differences, and it is the
// mean's in translation (−I / Δt: the frame's own position is not extrapolated), where the
// two-anchor trend's is (1 + κ) times that.
TEST(MotionTrendTest, FittedTargetJacobianMatchesDifferencesAndDoesNotAmplifyThePose) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  auto random_pose = [&] {
    return SE3(SO3::Exp(0.2 * Vec3(n(rng), n(rng), n(rng))), 0.2 * Vec3(n(rng), n(rng), n(rng)));
  };
  for (int trial = 0; trial < 20; ++trial) {
    const SE3 a = random_pose(), b = random_pose(), f = random_pose();
    const SO3 R_kf_p = random_pose().so3();
    Vec6 accel;
    accel << 3 * n(rng), 3 * n(rng), 3 * n(rng), 30 * n(rng), 30 * n(rng), 30 * n(rng);
    const double da = 1.0 / 30.0 * (1 + trial % 3), gain = 0.25 * (1 + trial % 4);
    const AnchoredVelocity cv = FittedTrendVelocity(a, da, accel, R_kf_p, 0.015, gain, f);
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k) {
      Vec6 d = Vec6::Zero();
      d(k) = h;
      const Vec6 plus = FittedTrendVelocity(a, da, accel, R_kf_p, 0.015, gain, SE3::Exp(d) * f).nu;
      const Vec6 minus =
          FittedTrendVelocity(a, da, accel, R_kf_p, 0.015, gain, SE3::Exp(-d) * f).nu;
      const Vec6 fd = (plus - minus) / (2 * h);
      EXPECT_LT((cv.d_nu_d_delta.col(k) - fd).norm(), 1e-6 * (1.0 + fd.norm()))
          << "parameter " << k << " trial " << trial;
    }
    const Mat3 d_v_d_rho = cv.d_nu_d_delta.block<3, 3>(0, 0);
    EXPECT_LT((d_v_d_rho + Mat3::Identity() / da).norm(), 1e-12);
    const double db = 2 * da;
    const AnchoredVelocity two = TrendVelocityFromAnchors(a, da, b, db, 0.015, gain, f);
    const double kappa = gain * (0.015 + 0.5 * da) / (0.5 * db);
    EXPECT_LT((two.d_nu_d_delta.block<3, 3>(0, 0) + (1 + kappa) * Mat3::Identity() / da).norm(),
              1e-9);
  }
}

}  // namespace
}  // namespace rsslam
