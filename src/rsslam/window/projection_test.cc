// The window's projection (projection.h): its pixel is the row camera's projection of the host
// row's ray, and its Jacobians for every block (both poses, both velocities, the inverse depth)
// match central differences, the target row's dependence included.
#include "rsslam/window/projection.h"

#include <gtest/gtest.h>

#include <random>

#include "rsslam/geometry/so3.h"

namespace rsslam::window {
namespace {

const PinholeCamera kCamera = PinholeCamera::Centred(640, 480, 500);

RollingShutterTiming Timing(double readout_s) {
  RollingShutterTiming t;
  t.readout_s = readout_s;
  return t;
}

struct Case {
  FramePose host, target;
  double u, v, idepth;
};

Case RandomCase(std::mt19937& rng, bool moving) {
  std::uniform_real_distribution<double> s(-1, 1);
  Case c;
  c.host.T_W_k =
      SE3(SO3::Exp(Vec3(s(rng), s(rng), s(rng)) * 0.05), Vec3(s(rng), s(rng), s(rng)) * 0.1);
  c.target.T_W_k = c.host.T_W_k * SE3(SO3::Exp(Vec3(s(rng), s(rng), s(rng)) * 0.08),
                                      Vec3(s(rng), s(rng), s(rng)) * 0.2);
  if (moving) {
    c.host.velocity << s(rng) * 0.8, s(rng) * 0.8, s(rng) * 0.8, s(rng) * 2, s(rng) * 2, s(rng) * 2;
    c.target.velocity << s(rng) * 0.8, s(rng) * 0.8, s(rng) * 0.8, s(rng) * 2, s(rng) * 2,
        s(rng) * 2;
  }
  c.u = 320 + 150 * s(rng);
  c.v = 240 + 100 * s(rng);
  c.idepth = 0.5 + 0.2 * s(rng);
  return c;
}

Eigen::Vector2d Pixel(const Case& c, const RowTimeModel& rows) {
  return ProjectPoint(kCamera, rows, c.host, c.target, c.u, c.v, c.idepth, false, 30).pixel;
}

// A perturbation of one variable: k in 0..5 pose (right increment), 6..11 velocity, of host or
// target; 24 the inverse depth.
Case Perturbed(Case c, int var, double eps) {
  FramePose& f = var < 12 ? c.host : c.target;
  const int k = var % 12;
  if (var == 24) {
    c.idepth += eps;
  } else if (k < 6) {
    Vec6 xi = Vec6::Zero();
    xi(k) = eps;
    f.T_W_k = f.T_W_k * SE3::Exp(xi);
  } else {
    f.velocity(k - 6) += eps;
  }
  return c;
}

void ExpectJacobiansMatch(double readout_s, bool moving) {
  const RowTimeModel rows = RowTimeModel::From(Timing(readout_s), kCamera);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Case c = RandomCase(rng, moving);
    // Enough fixed-point steps to converge: the Jacobians are those of the converged row.
    const Projection p =
        ProjectPoint(kCamera, rows, c.host, c.target, c.u, c.v, c.idepth, true, 30);
    ASSERT_TRUE(p.valid);
    for (int var = 0; var < 25; ++var) {
      const double eps = 1e-6;
      const Eigen::Vector2d num =
          (Pixel(Perturbed(c, var, eps), rows) - Pixel(Perturbed(c, var, -eps), rows)) / (2 * eps);
      const Eigen::Vector2d ana = var == 24  ? p.d_idepth
                                  : var < 12 ? Eigen::Vector2d(p.d_host.col(var))
                                             : Eigen::Vector2d(p.d_target.col(var - 12));
      EXPECT_LT((num - ana).norm(), 1e-5 * (1 + ana.norm()))
          << "trial " << trial << " var " << var << ": " << ana.transpose() << " vs "
          << num.transpose();
    }
  }
}

TEST(WindowProjection, JacobiansMatchFiniteDifferencesGlobalShutter) {
  ExpectJacobiansMatch(0.0, false);
}

TEST(WindowProjection, JacobiansMatchFiniteDifferencesRollingShutter) {
  ExpectJacobiansMatch(0.03, true);
}

// The pixel is where the target's row camera sees the host row camera's ray: both row times
// consistent with the pixels' own rows.
TEST(WindowProjection, PixelIsTheRowCamerasProjection) {
  const RowTimeModel rows = RowTimeModel::From(Timing(0.03), kCamera);
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const Case c = RandomCase(rng, true);
    const Projection p =
        ProjectPoint(kCamera, rows, c.host, c.target, c.u, c.v, c.idepth, false, 30);
    ASSERT_TRUE(p.valid);
    const double tau_h = rows.Tau((c.v - kCamera.cy) / kCamera.fy);
    const Vec3 X = PoseAtRowTime(c.host.T_W_k, c.host.velocity, tau_h) *
                   (kCamera.Unproject({c.u, c.v}) / c.idepth);
    const double tau_t = rows.Tau((p.pixel.y() - kCamera.cy) / kCamera.fy);
    const Eigen::Vector2d expect =
        kCamera.Project(PoseAtRowTime(c.target.T_W_k, c.target.velocity, tau_t).Inverse() * X);
    EXPECT_LT((expect - p.pixel).norm(), 1e-6) << trial;
  }
}

}  // namespace
}  // namespace rsslam::window
