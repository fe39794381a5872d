// Test-only helpers shared by the SE(3) tracker's unit and end-to-end tests: one shared
// keyframe of the test room with its semi-dense reference, random motions, pose errors.
#pragma once

#include <cmath>
#include <random>

#include "rsslam/testing/tracking_scene.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/tracking/tracking_reference.h"

namespace rsslam::testing {

inline constexpr double kDeg = M_PI / 180.0;

struct Keyframe {
  PinholeCamera cam = testing::TestCamera();
  TestRoom room;
  SE3 T_w_kf;
  TestRoom::View view;
  DepthMap depth;
  TrackingReference ref;
};

inline const Keyframe& SharedKeyframe() {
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
inline SE3 RandomMotion(std::mt19937* rng, double t_min, double t_max, double r_min, double r_max) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Vec3 td = Vec3(n(*rng), n(*rng), n(*rng)).normalized();
  const Vec3 rd = Vec3(n(*rng), n(*rng), n(*rng)).normalized();
  const double tm = t_min + (t_max - t_min) * u(*rng);
  const double rm = r_min + (r_max - r_min) * u(*rng);
  return SE3(SO3::Exp(rm * rd), tm * td);
}

inline double TranslationError(const SE3& a, const SE3& b) {
  return (a.translation() - b.translation()).norm();
}
inline double RotationErrorDeg(const SE3& a, const SE3& b) {
  return (a.so3() * b.so3().Inverse()).Log().norm() / kDeg;
}

inline TrackingFrame RenderFrame(const Keyframe& kf, const SE3& T_kf_f, int supersample = 2) {
  const TestRoom::View v = kf.room.Render(kf.cam, kf.T_w_kf * T_kf_f, supersample);
  return TrackingFrame::Build(v.image, kf.cam, 5);
}

// Tracks `num_perturbations` random guesses up to 5 cm / 5° around a true pose; returns how
// many converge to within 2 mm / 0.1° and counts the others that are not reported lost.
int BasinRun(int num_perturbations, int* wrong_but_tracked);

}  // namespace rsslam::testing
