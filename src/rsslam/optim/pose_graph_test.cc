#include "rsslam/optim/pose_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rsslam/optim/sim3_manifold.h"

namespace rsslam::optim {
namespace {

Sim3 RandomSim3(std::mt19937& rng, double scale_sigma) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec7 z;
  for (int k = 0; k < 7; ++k) z(k) = n(rng);
  z(6) *= scale_sigma;
  return Sim3::Exp(z);
}

double PoseDistance(const Sim3& a, const Sim3& b) { return (a.Inverse() * b).Log().norm(); }

TEST(Sim3Manifold, PlusMinusAreInversesAndPlusZeroIsIdentity) {
  std::mt19937 rng(11);
  Sim3LeftPlus m;
  for (int i = 0; i < 50; ++i) {
    const auto x = Sim3Params(RandomSim3(rng, 0.5));
    std::normal_distribution<double> n(0.0, 0.3);
    Vec7 d;
    for (int k = 0; k < 7; ++k) d(k) = n(rng);
    double y[8], back[7], y0[8];
    const double zero[7] = {0, 0, 0, 0, 0, 0, 0};
    ASSERT_TRUE(m.Plus(x.data(), d.data(), y));
    ASSERT_TRUE(m.Minus(y, x.data(), back));
    EXPECT_LT((Eigen::Map<Vec7>(back) - d).norm(), 1e-9);
    ASSERT_TRUE(m.Plus(x.data(), zero, y0));
    EXPECT_LT(PoseDistance(Sim3FromParams(y0), Sim3FromParams(x.data())), 1e-12);
  }
}

TEST(Sim3Manifold, PlusJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(12);
  const auto x = Sim3Params(RandomSim3(rng, 0.5));
  Sim3Manifold manifold;
  Eigen::Matrix<double, 8, 7, Eigen::RowMajor> J;
  ASSERT_TRUE(manifold.PlusJacobian(x.data(), J.data()));
  Sim3LeftPlus m;
  const double h = 1e-6;
  for (int k = 0; k < 7; ++k) {
    double dp[7] = {0, 0, 0, 0, 0, 0, 0}, dm[7] = {0, 0, 0, 0, 0, 0, 0};
    dp[k] = h;
    dm[k] = -h;
    double yp[8], ym[8];
    m.Plus(x.data(), dp, yp);
    m.Plus(x.data(), dm, ym);
    for (int r = 0; r < 8; ++r) EXPECT_NEAR(J(r, k), (yp[r] - ym[r]) / (2 * h), 1e-6);
  }
}

// A loop of keyframes on a circle with scale drift: the odometry edges alone accumulate drift,
// the loop edge lets the graph remove it.
struct LoopProblem {
  std::map<int, Sim3> truth;
  std::vector<PoseGraphEdge> edges;
  std::map<int, Sim3> drifted;
};

LoopProblem MakeLoop(int n, double noise, std::mt19937& rng) {
  LoopProblem p;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    p.truth[i] = Sim3(SO3::Exp(Vec3(0, a, 0)), 1.0, Vec3(3 * std::cos(a), 0.1 * i, 3 * std::sin(a)));
  }
  std::normal_distribution<double> nd(0.0, noise);
  auto noisy = [&](const Sim3& s) {
    Vec7 z;
    for (int k = 0; k < 7; ++k) z(k) = nd(rng);
    return Sim3::Exp(z) * s;
  };
  for (int i = 0; i + 1 < n; ++i) {
    PoseGraphEdge e;
    e.from = i;
    e.to = i + 1;
    // odometry with systematic scale drift of 2% per step plus noise
    e.S_from_to = noisy(p.truth[i].Inverse() * p.truth[i + 1]);
    p.edges.push_back(e);
  }
  // Drifted initial guess: chain the odometry with a 2 % per step scale error.
  p.drifted[0] = p.truth[0];
  for (int i = 0; i + 1 < n; ++i) {
    const Sim3 step = p.edges[i].S_from_to;
    const Sim3 drift(SO3(), 1.02, Vec3::Zero());
    p.drifted[i + 1] = p.drifted[i] * step * drift;
  }
  PoseGraphEdge loop;
  loop.from = n - 1;
  loop.to = 0;
  loop.S_from_to = noisy(p.truth[n - 1].Inverse() * p.truth[0]);
  p.edges.push_back(loop);
  return p;
}

TEST(PoseGraph, ExactMeasurementsRecoverTruthFromDriftedStart) {
  std::mt19937 rng(13);
  LoopProblem p = MakeLoop(12, 0.0, rng);
  std::map<int, Sim3> poses = p.drifted;
  double before = 0;
  for (auto& [id, S] : poses) before = std::max(before, PoseDistance(S, p.truth[id]));
  ASSERT_GT(before, 0.1);
  const auto summary = OptimisePoseGraph(p.edges, {0}, PoseGraphOptions{}, &poses);
  ASSERT_TRUE(summary.usable) << summary.report;
  for (auto& [id, S] : poses) EXPECT_LT(PoseDistance(S, p.truth[id]), 1e-6) << id;
  EXPECT_LT(summary.final_cost, 1e-12);
}

TEST(PoseGraph, NoisyLoopReducesEndPointError) {
  std::mt19937 rng(14);
  LoopProblem p = MakeLoop(20, 0.01, rng);
  std::map<int, Sim3> poses = p.drifted;
  const double end_before = (poses[19].translation() - p.truth[19].translation()).norm();
  OptimisePoseGraph(p.edges, {0}, PoseGraphOptions{}, &poses);
  const double end_after = (poses[19].translation() - p.truth[19].translation()).norm();
  EXPECT_LT(end_after, 0.25 * end_before) << end_before << " -> " << end_after;
}

TEST(PoseGraph, HuberLossLimitsTheDamageOfOneWrongEdge) {
  std::mt19937 rng(15);
  LoopProblem p = MakeLoop(12, 0.0, rng);
  // Add a duplicate odometry-parallel edge that is badly wrong, and strong odometry.
  for (auto& e : p.edges) e.information = 1e4 * Mat7::Identity();
  PoseGraphEdge bad;
  bad.from = 3;
  bad.to = 8;
  bad.S_from_to = Sim3(SO3::Exp(Vec3(0.5, 0, 0)), 1.5, Vec3(2, 0, 0)) *
                  (p.truth[3].Inverse() * p.truth[8]);
  p.edges.push_back(bad);
  std::map<int, Sim3> poses = p.truth;
  OptimisePoseGraph(p.edges, {0}, PoseGraphOptions{}, &poses);
  double worst = 0;
  for (auto& [id, S] : poses) worst = std::max(worst, PoseDistance(S, p.truth[id]));
  EXPECT_LT(worst, 0.02);
}

TEST(PoseGraph, EdgeErrorIsZeroForConsistentPoses) {
  std::mt19937 rng(16);
  const Sim3 a = RandomSim3(rng, 0.3), b = RandomSim3(rng, 0.3);
  PoseGraphEdge e;
  e.S_from_to = a.Inverse() * b;
  EXPECT_LT(EdgeError(e, a, b).norm(), 1e-12);
}

TEST(PoseGraph, WhitenedErrorNormIsTheErrorInTheSquareRootInformation) {
  std::mt19937 rng(17);
  const Sim3 a = RandomSim3(rng, 0.3), b = RandomSim3(rng, 0.3);
  PoseGraphEdge e;
  e.S_from_to = Sim3::Exp((Vec7() << 0.01, 0, 0, 0, 0, 0, 0).finished()) * (a.Inverse() * b);
  e.information = Mat7::Identity();
  const double plain = EdgeError(e, a, b).norm();
  ASSERT_GT(plain, 1e-3);
  EXPECT_NEAR(WhitenedErrorNorm(e, a, b), plain, 1e-12);
  e.information *= 400;  // σ twenty times smaller
  EXPECT_NEAR(WhitenedErrorNorm(e, a, b), 20 * plain, 1e-10);
}

// The drifted loop's newest keyframes move and the rest stay exactly where they were; an edge
// between two held keyframes, however wrong, changes nothing.
TEST(PoseGraph, APartSolveMovesOnlyItsVerticesAndIgnoresEdgesBetweenHeldOnes) {
  std::mt19937 rng(18);
  LoopProblem p = MakeLoop(12, 0.0, rng);
  PoseGraphEdge wrong;  // between held vertices 2 and 5
  wrong.from = 2;
  wrong.to = 5;
  wrong.S_from_to = Sim3(SO3::Exp(Vec3(0.4, 0, 0)), 2.0, Vec3(1, 0, 0));
  std::vector<PoseGraphEdge> with_wrong = p.edges;
  with_wrong.push_back(wrong);
  const std::set<int> movable = {8, 9, 10, 11};
  std::map<int, Sim3> poses = p.drifted, poses_wrong = p.drifted;
  const auto summary = OptimisePoseGraphPart(p.edges, movable, PoseGraphOptions{}, &poses);
  ASSERT_TRUE(summary.usable) << summary.report;
  OptimisePoseGraphPart(with_wrong, movable, PoseGraphOptions{}, &poses_wrong);
  for (int id = 0; id < 12; ++id) {
    if (movable.count(id)) {
      // Between held 7 (drifted) and held 0 (true) through the loop edge: moved.
      EXPECT_GT(PoseDistance(poses[id], p.drifted[id]), 1e-3) << id;
    } else {
      EXPECT_LT(PoseDistance(poses[id], p.drifted[id]), 1e-12) << id;
    }
    EXPECT_LT(PoseDistance(poses[id], poses_wrong[id]), 1e-12) << id;
  }
  // With every vertex but the gauge movable it is the whole solve.
  std::map<int, Sim3> whole = p.drifted, all = p.drifted;
  OptimisePoseGraph(p.edges, {0}, PoseGraphOptions{}, &whole);
  std::set<int> all_but_gauge;
  for (int id = 1; id < 12; ++id) all_but_gauge.insert(id);
  OptimisePoseGraphPart(p.edges, all_but_gauge, PoseGraphOptions{}, &all);
  for (int id = 0; id < 12; ++id) EXPECT_LT(PoseDistance(whole[id], all[id]), 1e-12) << id;
}

}  // namespace
}  // namespace rsslam::optim
