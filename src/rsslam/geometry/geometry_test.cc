#include <gtest/gtest.h>

#include <random>

#include "rsslam/geometry/se3.h"
#include "rsslam/geometry/sim3.h"
#include "rsslam/geometry/so3.h"

namespace rsslam {
namespace {

Vec3 RandomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Vec3(n(rng), n(rng), n(rng)).normalized();
}

TEST(SO3, ExpLogRoundTripNearZeroMidAndPi) {
  std::mt19937 rng(1);
  for (double angle : {0.0, 1e-12, 1e-8, 1e-5, 1e-3, 0.5, 2.0, M_PI - 1e-3, M_PI - 1e-7}) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 w = angle * RandomUnit(rng);
      const Vec3 back = SO3::Exp(w).Log();
      EXPECT_LT((back - w).norm(), 1e-9) << "angle " << angle;
      // and exp(log(R)) = R
      const SO3 R = SO3::Exp(w);
      EXPECT_LT((SO3::Exp(R.Log()).matrix() - R.matrix()).norm(), 1e-12);
    }
  }
}

TEST(SO3, LogAtExactlyPiGivesAnglePi) {
  const SO3 R = SO3::Exp(Vec3(0, 0, M_PI));
  EXPECT_NEAR(R.Log().norm(), M_PI, 1e-12);
  EXPECT_LT((SO3::Exp(R.Log()).matrix() - R.matrix()).norm(), 1e-12);
}

TEST(SO3, MatrixIsRodrigues) {
  const Vec3 w(0.3, -0.2, 0.9);
  const double th = w.norm();
  const Mat3 K = Hat(Vec3(w / th));
  const Mat3 expected = Mat3::Identity() + std::sin(th) * K + (1 - std::cos(th)) * K * K;
  EXPECT_LT((SO3::Exp(w).matrix() - expected).norm(), 1e-14);
}

TEST(SO3, LeftAndRightJacobiansMatchFiniteDifferences) {
  std::mt19937 rng(2);
  const double h = 1e-6;
  for (double angle : {1e-7, 0.1, 1.5, 3.0}) {
    const Vec3 w = angle * RandomUnit(rng);
    const Mat3 Jl = SO3LeftJacobian(w), Jr = SO3RightJacobian(w);
    Mat3 Jl_fd, Jr_fd;
    for (int k = 0; k < 3; ++k) {
      const Vec3 d = h * Vec3::Unit(k);
      // Exp(w + d) Exp(w)⁻¹ = Exp(J_l d)
      Jl_fd.col(k) = ((SO3::Exp(w + d) * SO3::Exp(w).Inverse()).Log() -
                      (SO3::Exp(w - d) * SO3::Exp(w).Inverse()).Log()) / (2 * h);
      Jr_fd.col(k) = ((SO3::Exp(w).Inverse() * SO3::Exp(w + d)).Log() -
                      (SO3::Exp(w).Inverse() * SO3::Exp(w - d)).Log()) / (2 * h);
    }
    EXPECT_LT((Jl - Jl_fd).norm(), 1e-6) << angle;
    EXPECT_LT((Jr - Jr_fd).norm(), 1e-6) << angle;
    EXPECT_LT((SO3LeftJacobianInverse(w) * Jl - Mat3::Identity()).norm(), 1e-9) << angle;
  }
}

TEST(SE3, ExpLogRoundTrip) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  for (double angle : {0.0, 1e-9, 1e-4, 1.0, M_PI - 1e-6}) {
    for (int i = 0; i < 20; ++i) {
      Vec6 xi;
      xi << u(rng), u(rng), u(rng), angle * RandomUnit(rng);
      EXPECT_LT((SE3::Exp(xi).Log() - xi).norm(), 1e-8) << angle;
    }
  }
}

TEST(SE3, ComposeInverseAndActionAgreeWithMatrices) {
  Vec6 a, b;
  a << 0.1, -0.4, 2.0, 0.3, 0.2, -0.5;
  b << -1.0, 0.5, 0.2, -0.9, 0.1, 0.4;
  const SE3 A = SE3::Exp(a), B = SE3::Exp(b);
  EXPECT_LT(((A * B).matrix() - A.matrix() * B.matrix()).norm(), 1e-12);
  EXPECT_LT((A.Inverse().matrix() - A.matrix().inverse()).norm(), 1e-12);
  const Vec3 p(0.3, 1.0, -2.0);
  EXPECT_LT((A * p - (A.matrix() * p.homogeneous()).head<3>()).norm(), 1e-12);
}

TEST(SE3, AdjointConjugatesExp) {
  Vec6 a, xi;
  a << 0.1, -0.4, 2.0, 0.3, 0.2, -0.5;
  xi << 0.01, 0.02, -0.03, 0.04, -0.01, 0.02;
  const SE3 A = SE3::Exp(a);
  const SE3 lhs = A * SE3::Exp(xi) * A.Inverse();
  const SE3 rhs = SE3::Exp(A.Adjoint() * xi);
  EXPECT_LT((lhs.matrix() - rhs.matrix()).norm(), 1e-12);
}

TEST(SE3, PointJacobianMatchesFiniteDifferences) {
  Vec6 a;
  a << 0.1, -0.4, 2.0, 0.3, 0.2, -0.5;
  const SE3 T = SE3::Exp(a);
  const Vec3 p(0.3, 1.0, -2.0);
  const auto J = DPointDLeftPerturbation(T * p);
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    const Vec6 d = h * Vec6::Unit(k);
    const Vec3 fd = ((SE3::Exp(d) * T) * p - (SE3::Exp(-d) * T) * p) / (2 * h);
    EXPECT_LT((J.col(k) - fd).norm(), 1e-6) << k;
  }
}

TEST(SE3, InterpolationHitsEndpointsAndExtrapolatesConstantVelocity) {
  Vec6 a, b;
  a << 0.1, -0.4, 2.0, 0.3, 0.2, -0.5;
  b << -1.0, 0.5, 0.2, -0.9, 0.1, 0.4;
  const SE3 A = SE3::Exp(a), B = SE3::Exp(b);
  for (auto f : {&InterpolateSlerpLinear, &InterpolateGeodesic}) {
    EXPECT_LT((f(A, B, 0.0).matrix() - A.matrix()).norm(), 1e-12);
    EXPECT_LT((f(A, B, 1.0).matrix() - B.matrix()).norm(), 1e-12);
    // Extrapolating to s = 2 equals applying the relative motion twice in rotation.
    const SE3 C = f(A, B, 2.0);
    const SO3 rel = A.so3().Inverse() * B.so3();
    EXPECT_LT((C.so3().matrix() - (B.so3() * rel).matrix()).norm(), 1e-12);
  }
  // SLERP + linear: translation is the straight line, also beyond [0, 1].
  const SE3 M = InterpolateSlerpLinear(A, B, -0.5);
  EXPECT_LT((M.translation() - (1.5 * A.translation() - 0.5 * B.translation())).norm(), 1e-12);
}

TEST(Sim3, ExpLogRoundTripIncludingScaleFarFromOne) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-2, 2);
  for (double sigma : {0.0, 1e-7, 1e-3, -0.7, std::log(50.0), std::log(0.01)}) {
    for (double angle : {0.0, 1e-8, 0.7, M_PI - 1e-5}) {
      Vec7 z;
      z << u(rng), u(rng), u(rng), angle * RandomUnit(rng), sigma;
      const Vec7 back = Sim3::Exp(z).Log();
      EXPECT_LT((back - z).norm(), 1e-7) << "sigma " << sigma << " angle " << angle;
    }
  }
}

TEST(Sim3, ExpMatchesMatrixExponential) {
  // Compare against the 4×4 matrix exponential computed by a long Taylor series.
  for (double sigma : {0.0, 3e-6, 0.4, -1.5}) {
    for (double angle : {0.0, 2e-6, 1.2}) {
      Vec7 z;
      z << 0.3, -0.6, 0.9, angle * Vec3(0.6, 0.0, 0.8), sigma;
      Eigen::Matrix4d X = Eigen::Matrix4d::Zero();
      X.block<3, 3>(0, 0) = Hat(Vec3(z.segment<3>(3))) + sigma * Mat3::Identity();
      X.block<3, 1>(0, 3) = z.head<3>();
      Eigen::Matrix4d E = Eigen::Matrix4d::Identity(), term = Eigen::Matrix4d::Identity();
      for (int k = 1; k < 40; ++k) {
        term = term * X / k;
        E += term;
      }
      EXPECT_LT((Sim3::Exp(z).matrix() - E).norm(), 1e-10) << sigma << " " << angle;
    }
  }
}

TEST(Sim3, GroupOperationsAndAdjoint) {
  Vec7 a, z;
  a << 0.5, -1.0, 0.2, 0.4, -0.3, 0.8, std::log(3.5);
  z << 0.01, -0.02, 0.03, 0.02, 0.01, -0.03, 0.05;
  const Sim3 S = Sim3::Exp(a);
  EXPECT_NEAR(S.scale(), 3.5, 1e-12);
  EXPECT_LT(((S * S.Inverse()).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-12);
  EXPECT_LT(((S * Sim3::Exp(z)).matrix() - S.matrix() * Sim3::Exp(z).matrix()).norm(), 1e-12);
  const Sim3 lhs = S * Sim3::Exp(z) * S.Inverse();
  const Sim3 rhs = Sim3::Exp(S.Adjoint() * z);
  EXPECT_LT((lhs.matrix() - rhs.matrix()).norm(), 1e-11);
}

TEST(Sim3, PointJacobianMatchesFiniteDifferences) {
  Vec7 a;
  a << 0.5, -1.0, 0.2, 0.4, -0.3, 0.8, std::log(0.2);
  const Sim3 S = Sim3::Exp(a);
  const Vec3 p(1.0, 2.0, 3.0);
  const auto J = DPointDLeftPerturbationSim3(S * p);
  const double h = 1e-6;
  for (int k = 0; k < 7; ++k) {
    const Vec7 d = h * Vec7::Unit(k);
    const Vec3 fd = ((Sim3::Exp(d) * S) * p - (Sim3::Exp(-d) * S) * p) / (2 * h);
    EXPECT_LT((J.col(k) - fd).norm(), 1e-6) << k;
  }
}

}  // namespace
}  // namespace rsslam
