// The window back end (window_backend.h) on exact keyframes of the simulator's slow preset: the
// pose-graph edges it returns hold the keyframes' true relative poses far better than the
// perturbed tracking poses they were given, with a positive-definite information.
#include "rsslam/system/window_backend.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "rsslam/testing/depth_util.h"
#include "rsslam/testing/tracking_scene.h"

namespace rsslam::system {
namespace {

constexpr int kKeyframes = 5, kFrameStep = 9;

// Keyframe k of the sequence with its exact semi-dense depth (metres: scale 1).
std::unique_ptr<KeyframeSlot> MakeSlot(const depth::testing::TestSequence& seq, int k) {
  const depth::testing::RenderedView v = seq.View(k * kFrameStep);
  auto slot = std::make_unique<KeyframeSlot>();
  slot->id = k;
  slot->t_s = v.frame.timestamp_s;
  slot->kf.frame = v.frame;
  slot->kf.depth = testing::SemiDenseDepth(v.frame.image(0), v.z_depth, 8.0f);
  slot->kf.S_w_kf = Sim3(seq.T_w_c(k * kFrameStep));
  return slot;
}

double RotationErrorDeg(const Sim3& a, const Sim3& b) {
  return (a.so3().Inverse() * b.so3()).Log().norm() * 180.0 / M_PI;
}

TEST(WindowBackend, EdgesHoldTheTrueRelativePosesOfPerturbedKeyframes) {
  const depth::testing::TestSequence seq(320, 240);
  SystemOptions o;
  o.camera = seq.camera();
  o.window.num_keyframes = 4;  // the fifth keyframe marginalises the first
  o.window.num_points = 900;
  WindowBackend backend(o);
  std::vector<std::unique_ptr<KeyframeSlot>> slots;
  for (int k = 0; k < kKeyframes; ++k) slots.push_back(MakeSlot(seq, k));
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0, 1);
  double given_t = 0, given_r = 0;
  std::vector<optim::PoseGraphEdge> edges;
  for (int k = 1; k < kKeyframes; ++k) {
    const Sim3 truth = slots[k - 1]->kf.S_w_kf.Inverse() * slots[k]->kf.S_w_kf;
    Vec7 xi;  // 6 mm and 0.3° of tracking error
    xi << 0.006 * n(rng), 0.006 * n(rng), 0.006 * n(rng), 0.005 * n(rng), 0.005 * n(rng),
        0.005 * n(rng), 0.0;
    const Sim3 given = truth * Sim3::Exp(xi);
    given_t = std::max(given_t, (given.translation() - truth.translation()).norm());
    given_r = std::max(given_r, RotationErrorDeg(given, truth));
    edges = backend.OnKeyframe(*slots[k - 1], slots[k - 1]->kf.S_w_kf, *slots[k], given);
  }
  // The fifth keyframe's solve (before the first leaves): 4 consecutive pairs.
  ASSERT_EQ(edges.size(), 4u);
  for (const optim::PoseGraphEdge& e : edges) {
    const Sim3 truth = slots[e.from]->kf.S_w_kf.Inverse() * slots[e.to]->kf.S_w_kf;
    const double t_err = (e.S_from_to.translation() - truth.translation()).norm();
    const double r_err = RotationErrorDeg(e.S_from_to, truth);
    std::printf("edge %d-%d: %.2f mm, %.3f deg (given at most %.2f mm, %.3f deg)\n", e.from, e.to,
                1e3 * t_err, r_err, 1e3 * given_t, given_r);
    EXPECT_EQ(e.to, e.from + 1);
    EXPECT_LT(t_err, 0.25 * given_t);
    EXPECT_LT(r_err, 0.25 * given_r);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat7>(e.information).eigenvalues().minCoeff(), 0);
  }
}

// The median over a map's estimates of |ln(ρ / ρ_true) − their median|: its error of shape, which
// the scale the keyframe is known in does not enter.
double ShapeError(const DepthMap& depth, const DepthMap& truth) {
  std::vector<double> e;
  for (size_t i = 0; i < depth.size(); ++i) {
    if (depth.valid[i] && truth.valid[i]) e.push_back(std::log(depth.idepth[i] / truth.idepth[i]));
  }
  const double m = depth::testing::Percentile(e, 0.5);
  for (double& x : e) x = std::abs(x - m);
  return depth::testing::Percentile(e, 0.5);
}

// The new keyframe's depth, off the truth by a smooth factor as a filter's propagated depth is,
// comes out of the window corrected by its points (hosted in the exact keyframes before it).
TEST(WindowBackend, TheNewKeyframesDepthTakesTheWindowsCorrection) {
  const depth::testing::TestSequence seq(320, 240);
  SystemOptions o;
  o.camera = seq.camera();
  o.window.num_keyframes = 4;
  o.window.num_points = 900;
  WindowBackend backend(o);
  std::vector<std::unique_ptr<KeyframeSlot>> slots;
  for (int k = 0; k < 4; ++k) slots.push_back(MakeSlot(seq, k));
  for (int k = 1; k < 4; ++k) {
    const DepthMap truth = slots[k]->kf.depth;
    DepthMap& d = slots[k]->kf.depth;
    for (int y = 0; y < d.height; ++y) {
      for (int x = 0; x < d.width; ++x) {
        const double xn = 2.0 * x / d.width - 1, yn = 2.0 * y / d.height - 1;
        const int i = d.index(x, y);
        d.idepth[i] *= static_cast<float>(std::exp(0.15 * xn - 0.1 * yn));
        d.idepth_smoothed[i] = d.idepth[i];
      }
    }
    const double before = ShapeError(d, truth);
    Vec7 xi;  // 3 mm and 0.1° of tracking error
    xi << 0.003, -0.002, 0.001, 0.002, -0.001, 0.001, 0.0;
    const Sim3 given = slots[k - 1]->kf.S_w_kf.Inverse() * slots[k]->kf.S_w_kf * Sim3::Exp(xi);
    backend.OnKeyframe(*slots[k - 1], slots[k - 1]->kf.S_w_kf, *slots[k], given);
    const double after = ShapeError(d, truth);
    std::printf("keyframe %d: shape error %.4f before the window, %.4f after\n", k, before, after);
    EXPECT_GT(before, 0.04);
    EXPECT_LT(after, 0.3 * before);
  }
  EXPECT_EQ(backend.depth_corrections(), 3);
}

// Aware mode: the window's frames are raw rolling-shutter images (here turning at 1.5 rad/s and
// moving over a 30 ms readout, about 10 px of skew at the bottom row) at their tracked velocities,
// while the keyframes' depth is in their rectified (first-row) images; the edges still hold the
// true relative poses.
TEST(WindowBackend, RawRollingShutterFramesGiveTheTrueRelativePoses) {
  const depth::testing::TestSequence seq(320, 240);
  SystemOptions o;
  o.camera = seq.camera();
  o.rolling_shutter.mode = RollingShutterMode::kAware;
  o.timing.readout_s = 0.03;
  o.window.num_keyframes = 4;
  o.window.num_points = 900;
  Vec6 velocity;  // first-row camera, metres and radians per second
  velocity << 0.2, -0.1, 0.3, 0.3, 1.5, -0.2;
  std::vector<std::unique_ptr<KeyframeSlot>> slots;
  std::vector<ImageF> raw;
  for (int k = 0; k < kKeyframes; ++k) {
    slots.push_back(MakeSlot(seq, k));
    std::vector<SE3> rows;
    for (int y = 0; y < o.camera.height; ++y) {
      const double tau = o.timing.RowTime(0.0, y, o.camera.height);
      rows.push_back(PoseAtRowTime(seq.T_w_c(k * kFrameStep), velocity, tau));
    }
    raw.push_back(seq.RenderRows(rows));
  }
  // The window's worst edge errors (mm, deg) with the raw frames given at `nu`.
  auto worst_errors = [&](const Vec6& nu, double* given_t, double* given_r) {
    WindowBackend backend(o);
    std::mt19937 rng(7);
    std::normal_distribution<double> n(0, 1);
    std::vector<optim::PoseGraphEdge> edges;
    for (int k = 1; k < kKeyframes; ++k) {
      const Sim3 truth = slots[k - 1]->kf.S_w_kf.Inverse() * slots[k]->kf.S_w_kf;
      Vec7 xi;
      xi << 0.006 * n(rng), 0.006 * n(rng), 0.006 * n(rng), 0.005 * n(rng), 0.005 * n(rng),
          0.005 * n(rng), 0.0;
      const Sim3 given = truth * Sim3::Exp(xi);
      *given_t = std::max(*given_t, 1e3 * (given.translation() - truth.translation()).norm());
      *given_r = std::max(*given_r, RotationErrorDeg(given, truth));
      // The first keyframe's raw frame is never handed over: the window starts at the second.
      edges = backend.OnKeyframe(*slots[k - 1], slots[k - 1]->kf.S_w_kf, *slots[k], given,
                                 {&raw[k], nu});
    }
    EXPECT_EQ(edges.size(), 3u);
    Eigen::Vector2d worst = Eigen::Vector2d::Zero();
    for (const optim::PoseGraphEdge& e : edges) {
      const Sim3 truth = slots[e.from]->kf.S_w_kf.Inverse() * slots[e.to]->kf.S_w_kf;
      worst = worst.cwiseMax(
          Eigen::Vector2d(1e3 * (e.S_from_to.translation() - truth.translation()).norm(),
                          RotationErrorDeg(e.S_from_to, truth)));
    }
    return worst;
  };
  double given_t = 0, given_r = 0;
  const Eigen::Vector2d rows = worst_errors(velocity, &given_t, &given_r);
  const Eigen::Vector2d still = worst_errors(Vec6::Zero(), &given_t, &given_r);
  std::printf(
      "raw frames: worst edge %.2f mm, %.3f deg at the velocity, %.2f mm, %.3f deg "
      "without it (given at most %.2f mm, %.3f deg)\n",
      rows[0], rows[1], still[0], still[1], given_t, given_r);
  EXPECT_LT(rows[0], 0.25 * given_t);
  EXPECT_LT(rows[1], 0.25 * given_r);
  // Read as still frames, the same images give a window several times further off.
  EXPECT_LT(3.0 * rows[0], still[0]);
  EXPECT_LT(3.0 * rows[1], still[1]);
}

// A solve that moves the newest edge beyond the allowed change hands the graph nothing (here
// every refinement is beyond it), and the window starts again from the new keyframe.
TEST(WindowBackend, ASolveBeyondTheAllowedChangeGivesNoEdges) {
  const depth::testing::TestSequence seq(320, 240);
  SystemOptions o;
  o.camera = seq.camera();
  o.window.num_points = 600;
  o.window.max_edge_change_translation = 1e-9;
  WindowBackend backend(o);
  std::vector<std::unique_ptr<KeyframeSlot>> slots;
  for (int k = 0; k < 3; ++k) slots.push_back(MakeSlot(seq, k));
  auto given = [&](int k) {  // 6 mm off the truth
    Vec7 xi;
    xi << 0.006, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;
    return slots[k - 1]->kf.S_w_kf.Inverse() * slots[k]->kf.S_w_kf * Sim3::Exp(xi);
  };
  EXPECT_TRUE(backend.OnKeyframe(*slots[0], slots[0]->kf.S_w_kf, *slots[1], given(1)).empty());
  EXPECT_TRUE(backend.OnKeyframe(*slots[1], slots[1]->kf.S_w_kf, *slots[2], given(2)).empty());
  EXPECT_EQ(backend.depth_corrections(), 0);  // a rejected solve corrects nothing
  // With the default check the same keyframes give the window's edges.
  SystemOptions defaults = o;
  defaults.window.max_edge_change_translation = SystemOptions().window.max_edge_change_translation;
  WindowBackend checked(defaults);
  EXPECT_EQ(checked.OnKeyframe(*slots[0], slots[0]->kf.S_w_kf, *slots[1], given(1)).size(), 1u);
  EXPECT_EQ(checked.OnKeyframe(*slots[1], slots[1]->kf.S_w_kf, *slots[2], given(2)).size(), 2u);
}

}  // namespace
}  // namespace rsslam::system
