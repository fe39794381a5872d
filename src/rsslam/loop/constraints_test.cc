#include "rsslam/loop/constraints.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "rsslam/image/image.h"
#include "rsslam/testing/sim_scene.h"

namespace rsslam::loop {
namespace {

constexpr double kDeg = M_PI / 180.0;

PinholeCamera Camera() { return sim::testing::SmallCamera(320, 240); }

// A keyframe rendered by the simulator with a semi-dense map from the true depth: pixels with
// enough image gradient, inverse depth normalised to mean 1 as the system does (so each keyframe
// has its own scale, S_w_kf's scale = 1 / mean metric inverse depth).
struct RenderedKeyframe {
  Keyframe kf;
  KeyframeAlignmentData data;
};

RenderedKeyframe Render(const sim::Scene& scene, const SE3& T_w_c) {
  const PinholeCamera cam = Camera();
  sim::RenderOptions ro;
  ro.num_threads = 1;
  const sim::Renderer renderer(scene, cam, ro);
  const sim::RenderedFrame f = renderer.RenderGlobalShutter(T_w_c);
  RenderedKeyframe r;
  r.kf.frame = Frame::Build(0, 0.0, f.image, cam, 5);
  DepthMap& d = r.kf.depth;
  d.Reset(cam.width, cam.height);
  double sum = 0;
  int n = 0;
  for (int y = 1; y + 1 < cam.height; ++y) {
    for (int x = 1; x + 1 < cam.width; ++x) {
      const float gx = 0.5f * (f.image(x + 1, y) - f.image(x - 1, y));
      const float gy = 0.5f * (f.image(x, y + 1) - f.image(x, y - 1));
      const float z = f.depth(x, y);
      if (!(z > 0) || gx * gx + gy * gy < 36.0f) continue;
      const int i = d.index(x, y);
      d.idepth[i] = d.idepth_smoothed[i] = 1.0f / z;
      d.valid[i] = 1;
      d.validity[i] = 20;
      sum += 1.0 / z;
      ++n;
    }
  }
  const float mean = static_cast<float>(sum / std::max(1, n));
  for (size_t i = 0; i < d.size(); ++i) {
    if (!d.valid[i]) continue;
    d.idepth[i] /= mean;
    d.idepth_smoothed[i] = d.idepth[i];
    // A converged estimate: σ of 2% of the inverse depth.
    d.idepth_var[i] = std::pow(0.02f * d.idepth[i], 2.0f);
  }
  r.kf.S_w_kf = Sim3(T_w_c.so3(), 1.0 / mean, T_w_c.translation());
  r.data = BuildAlignmentData(r.kf, cam, TrackingReference::Options{}, 1);
  return r;
}

SE3 CentrePose(const sim::Scene& scene, double yaw_deg) {
  const sim::SceneBounds& b = scene.Bounds();
  return SE3(SO3::Exp(Vec3(0, yaw_deg * kDeg, 0)), 0.5 * (b.free_min_w + b.free_max_w));
}

struct PoseError {
  double translation, rotation_deg, log_scale;
};
PoseError Error(const Sim3& est, const Sim3& truth) {
  const Sim3 e = truth.Inverse() * est;
  return {e.translation().norm(), e.so3().Log().norm() / kDeg, std::abs(std::log(e.scale()))};
}

// Two overlapping views with different map scales: both alignments converge from a perturbed
// guess, agree, and the edge is the true relative Sim(3).
TEST(LoopConstraintTest, OverlappingKeyframesGiveTheTrueRelativeSim3) {
  const sim::Scene& scene = sim::testing::SmallRoom();
  const SE3 T_w_a = CentrePose(scene, 10.0);
  const SE3 T_w_b = T_w_a * SE3(SO3::Exp(Vec3(0.02, -0.06, 0.01)), Vec3(0.12, -0.03, 0.08));
  const RenderedKeyframe a = Render(scene, T_w_a);
  const RenderedKeyframe b = Render(scene, T_w_b);
  const Sim3 S_a_b_true = a.kf.S_w_kf.Inverse() * b.kf.S_w_kf;
  // The guess as drifted graph poses would give it: a few cm (in a's units), 1.5°, 4% scale.
  const Sim3 guess =
      Sim3::Exp((Vec7() << 0.03, -0.02, 0.02, 0.01, 0.02, -0.015, 0.04).finished()) * S_a_b_true;
  const ConstraintOptions options;
  const Sim3Constraint c = ComputeConstraint(0, a.data, 5, b.data, guess, options);
  std::printf("rejection '%s', reciprocal error %.5f %.4f deg %.5f, scale %.4f (true %.4f)\n",
              c.rejection.c_str(), c.reciprocal_error.head<3>().norm(),
              c.reciprocal_error.segment<3>(3).norm() / kDeg, c.reciprocal_error(6),
              c.edge.S_from_to.scale(), S_a_b_true.scale());
  ASSERT_TRUE(c.accepted) << c.rejection;
  EXPECT_EQ(c.edge.from, 0);
  EXPECT_EQ(c.edge.to, 5);
  const PoseError e = Error(c.edge.S_from_to, S_a_b_true);
  std::printf("edge error: %.5f units, %.4f deg, log scale %.5f\n", e.translation, e.rotation_deg,
              e.log_scale);
  // a's units: 1 ≈ the mean scene depth (~2 m), so 0.005 is ~1 cm.
  EXPECT_LT(e.translation, 0.005);
  EXPECT_LT(e.rotation_deg, 0.15);
  EXPECT_LT(e.log_scale, 0.005);
  // The information is symmetric positive definite (the pose graph factors it).
  const Mat7& I = c.edge.information;
  EXPECT_LT((I - I.transpose()).norm(), 1e-9 * I.norm());
  EXPECT_EQ(Eigen::LLT<Mat7>(I).info(), Eigen::Success);
}

// A pair whose graph guess has drifted as over a loop (30% in scale, 8° and a tenth of the
// scene depth): the scale-free initialisation (both directions on their own) recovers the true
// relative pose. (On these exact depth maps the Sim(3) alignment from the guess converges too;
// on a real loop's inconsistent maps it is the initialisation that makes the difference.)
TEST(LoopConstraintTest, ScaleFreeInitialisationRecoversADriftedGuess) {
  const sim::Scene& scene = sim::testing::SmallRoom();
  const SE3 T_w_a = CentrePose(scene, 30.0);
  const SE3 T_w_b = T_w_a * SE3(SO3::Exp(Vec3(0.01, 0.03, -0.01)), Vec3(0.05, 0.02, -0.04));
  const RenderedKeyframe a = Render(scene, T_w_a);
  const RenderedKeyframe b = Render(scene, T_w_b);
  const Sim3 S_a_b_true = a.kf.S_w_kf.Inverse() * b.kf.S_w_kf;
  const Sim3 guess =
      Sim3::Exp((Vec7() << 0.08, -0.05, 0.03, 0.05, 0.12, -0.04, std::log(1.3)).finished()) *
      S_a_b_true;
  const ConstraintOptions options;
  const Sim3Constraint c = ComputeConstraint(0, a.data, 20, b.data, guess, options, true);
  ASSERT_TRUE(c.accepted) << c.rejection;
  const PoseError e = Error(c.edge.S_from_to, S_a_b_true);
  std::printf("edge error: %.5f units, %.4f deg, log scale %.5f\n", e.translation, e.rotation_deg,
              e.log_scale);
  EXPECT_LT(e.translation, 0.01);
  EXPECT_LT(e.rotation_deg, 0.3);
  EXPECT_LT(e.log_scale, 0.01);
}

// Unrelated views (the camera turned round, and another scene at the same pose) claimed to be
// the same place by the graph are not accepted.
TEST(LoopConstraintTest, UnrelatedViewsAreRejected) {
  const sim::Scene& scene = sim::testing::SmallRoom();
  const SE3 T_w_a = CentrePose(scene, 10.0);
  const RenderedKeyframe a = Render(scene, T_w_a);
  const ConstraintOptions options;
  {
    const RenderedKeyframe b = Render(scene, CentrePose(scene, 190.0));
    const Sim3Constraint c = ComputeConstraint(0, a.data, 1, b.data, Sim3(), options);
    std::printf("turned round: '%s'\n", c.rejection.c_str());
    EXPECT_FALSE(c.accepted);
    EXPECT_FALSE(c.rejection.empty());
  }
  {
    const RenderedKeyframe b = Render(sim::testing::SmallBoxes(), T_w_a);
    const Sim3Constraint c = ComputeConstraint(0, a.data, 1, b.data, Sim3(), options);
    std::printf("other scene: '%s'\n", c.rejection.c_str());
    EXPECT_FALSE(c.accepted);
    EXPECT_FALSE(c.rejection.empty());
  }
  // Also with the scale-free initialisation (its recovery guesses try harder to fit).
  for (const double yaw : {190.0, 60.0}) {
    const RenderedKeyframe b = Render(scene, CentrePose(scene, yaw));
    const Sim3Constraint c = ComputeConstraint(0, a.data, 30, b.data, Sim3(), options, true);
    std::printf("yaw %.0f, scale-free: '%s'\n", yaw, c.rejection.c_str());
    EXPECT_FALSE(c.accepted);
  }
}

// The reciprocal check itself: a tight threshold turns a correct pair down, and its error is
// what the two alignments disagree by.
TEST(LoopConstraintTest, ReciprocalThresholdIsApplied) {
  const sim::Scene& scene = sim::testing::SmallRoom();
  const SE3 T_w_a = CentrePose(scene, -20.0);
  const SE3 T_w_b = T_w_a * SE3(SO3::Exp(Vec3(-0.01, 0.05, 0.0)), Vec3(-0.1, 0.02, 0.05));
  const RenderedKeyframe a = Render(scene, T_w_a);
  const RenderedKeyframe b = Render(scene, T_w_b);
  const Sim3 S_a_b_true = a.kf.S_w_kf.Inverse() * b.kf.S_w_kf;
  ConstraintOptions options;
  const Sim3Constraint ok = ComputeConstraint(0, a.data, 1, b.data, S_a_b_true, options);
  ASSERT_TRUE(ok.accepted) << ok.rejection;
  const Vec7 expected = (ok.forward.S_ref_cur * ok.backward.S_ref_cur).Log();
  EXPECT_LT((ok.reciprocal_error - expected).norm(), 1e-12);
  EXPECT_GT(ok.reciprocal_error.norm(), 0.0);  // two independent alignments never agree exactly
  options.reciprocal.max_translation = 0.1 * ok.reciprocal_error.head<3>().norm();
  options.reciprocal.max_rotation_deg = 0.1 * ok.reciprocal_error.segment<3>(3).norm() / kDeg;
  options.reciprocal.max_log_scale = 0.1 * std::abs(ok.reciprocal_error(6)) + 1e-12;
  const Sim3Constraint tight = ComputeConstraint(0, a.data, 1, b.data, S_a_b_true, options);
  EXPECT_FALSE(tight.accepted);
  EXPECT_NE(tight.rejection.find("reciprocal"), std::string::npos) << tight.rejection;
}

TEST(LoopCandidatesTest, NearInPoseAndViewDirectionExcludingRecent) {
  CandidateOptions o;
  o.max_distance = 0.5;
  o.max_view_angle_deg = 30.0;
  o.num_recent_excluded = 2;
  o.max_candidates = 3;
  // The new keyframe at the origin with scale 2: distances are in its units (world / 2).
  const KeyframePose now{10, Sim3(SO3(), 2.0, Vec3::Zero())};
  auto at = [](int id, const Vec3& c, double yaw_deg) {
    return KeyframePose{id, Sim3(SO3::Exp(Vec3(0, yaw_deg * kDeg, 0)), 1.0, c)};
  };
  const std::vector<KeyframePose> kfs = {
      at(0, Vec3(0.2, 0, 0), 5),    // near, similar view: candidate (0.1 units, 5°)
      at(1, Vec3(0.9, 0, 0), 0),    // 0.45 units: candidate, second by distance
      at(2, Vec3(1.1, 0, 0), 0),    // 0.55 units: too far
      at(3, Vec3(0.1, 0, 0), 40),   // views 40° apart: no overlap
      at(4, Vec3(0, 0.1, 0), 170),  // turned round
      at(5, Vec3(0, 0, 0.6), 20),   // 0.3 units, 20°: candidate
      at(8, Vec3(0, 0, 0), 0),      // too recent (10 − 8 ≤ 2)
      at(9, Vec3(0, 0, 0), 0),      // the parent
      now,                          // itself
  };
  const std::vector<int> c = SelectCandidates(kfs, now, o);
  ASSERT_EQ(c.size(), 3u);
  // Scores: id 0: 0.2 + 0.167; id 5: 0.6 + 0.667; id 1: 0.9 + 0.
  EXPECT_EQ(c[0], 0);
  EXPECT_EQ(c[1], 1);
  EXPECT_EQ(c[2], 5);
  o.max_candidates = 1;
  EXPECT_EQ(SelectCandidates(kfs, now, o), std::vector<int>{0});
}

TEST(LoopCandidatesTest, AtMostMaxNearCandidatesNearInId) {
  CandidateOptions o;
  o.max_distance = 1.0;
  o.max_candidates = 3;
  o.max_near_candidates = 1;
  const KeyframePose now{20, Sim3()};
  auto at = [](int id, double x) { return KeyframePose{id, Sim3(SO3(), 1.0, Vec3(x, 0, 0))}; };
  // By distance: 17, 16, 15 (near in id), then 2 and 1 (a loop apart).
  const std::vector<KeyframePose> kfs = {at(17, 0.1), at(16, 0.2), at(15, 0.3), at(2, 0.4),
                                         at(1, 0.5)};
  // Without a gap every one counts as far: the three nearest in pose.
  EXPECT_EQ(SelectCandidates(kfs, now, o), (std::vector<int>{17, 16, 15}));
  // Ids within 10 of 20 are near: only the best of them, the rest go to the loop candidates.
  EXPECT_EQ(SelectCandidates(kfs, now, o, 10), (std::vector<int>{17, 2, 1}));
  o.max_near_candidates = -1;  // no separate limit
  EXPECT_EQ(SelectCandidates(kfs, now, o, 10), (std::vector<int>{17, 16, 15}));
  o.max_near_candidates = 0;
  EXPECT_EQ(SelectCandidates(kfs, now, o, 10), (std::vector<int>{2, 1}));
}

}  // namespace
}  // namespace rsslam::loop
