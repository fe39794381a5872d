// The window back end (window_backend.h) on exact keyframes of the simulator's slow preset: the
// pose-graph edges it returns hold the keyframes' true relative poses far better than the
// perturbed tracking poses they were given, with a positive-definite information.
#include "rsslam/system/window_backend.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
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
  // With the default check the same keyframes give the window's edges.
  SystemOptions defaults = o;
  defaults.window.max_edge_change_translation = SystemOptions().window.max_edge_change_translation;
  WindowBackend checked(defaults);
  EXPECT_EQ(checked.OnKeyframe(*slots[0], slots[0]->kf.S_w_kf, *slots[1], given(1)).size(), 1u);
  EXPECT_EQ(checked.OnKeyframe(*slots[1], slots[1]->kf.S_w_kf, *slots[2], given(2)).size(), 2u);
}

}  // namespace
}  // namespace rsslam::system
