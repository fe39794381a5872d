#include "rsslam/eval/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "rsslam/util/error.h"

namespace rsslam::eval {
namespace {

SE3 Pose(double t) {
  // A wobbly 3D loop: positions span all three axes.
  return SE3(SO3::Exp(Vec3(0.1 * std::sin(t), 0.2 * std::cos(0.5 * t), 0.3 * t)),
             Vec3(3 * std::cos(0.4 * t), 2 * std::sin(0.4 * t), 0.5 * std::sin(1.3 * t)));
}

TrajectoryInput Sampled(const std::string& name, double t0, double dt, int n,
                        const Sim3& S = Sim3()) {
  TrajectoryInput in;
  in.name = name;
  for (int i = 0; i < n; ++i) {
    StampedPose p;
    p.t = t0 + i * dt;
    const SE3 T = Pose(p.t);
    // The pose seen through S: position S·t, orientation R_S·R.
    p.T_w_c = SE3(S.so3() * T.so3(), S * T.translation());
    in.poses.push_back(p);
    in.frame_index.push_back(i);
  }
  return in;
}

TEST(Evaluate, TrajectoryUnderAKnownSim3IsAlignedBackExactly) {
  const Sim3 S_est_ref(SO3::Exp(Vec3(0.3, -1.2, 2.0)), 0.37, Vec3(4, -2, 7));
  const TrajectoryInput ref = Sampled("gt.txt", 0.0, 0.01, 2000);
  // The estimate at 30 Hz, stamps 1 ms off, in its own frame and scale.
  const TrajectoryInput est = Sampled("est.txt", 0.001, 1.0 / 30, 590, S_est_ref);
  EvalOptions o;
  const EvalResult r = Evaluate(ref, est, o);
  EXPECT_EQ(r.pairs, 590u);
  // Pairs are 1 ms apart in time, so the fit is close but not exact ...
  EXPECT_NEAR(r.S_ref_est.scale(), 1.0 / 0.37, 1e-4);
  // ... and exact when the reference has poses at the estimate's stamps.
  const TrajectoryInput ref_exact = Sampled("gt.txt", 0.001, 1.0 / 30, 590);
  const EvalResult e = Evaluate(ref_exact, est, o);
  EXPECT_NEAR(e.S_ref_est.scale(), 1.0 / 0.37, 1e-12);
  EXPECT_LT(e.ate_m.max, 1e-9);
  EXPECT_LT(e.ate_rot_deg.max, 1e-9);
  EXPECT_LT(e.hedborg.per_length_m, 1e-9);
  ASSERT_TRUE(e.rpe.has_value());
  EXPECT_LT(e.rpe->trans_m.max, 1e-9);
  EXPECT_LT(e.rpe->rot_deg.max, 1e-7);
}

TEST(Evaluate, Se3AndFirstFrameAlignment) {
  const SE3 T(SO3::Exp(Vec3(0.1, 0.2, 0.3)), Vec3(1, 2, 3));
  const TrajectoryInput ref = Sampled("gt.txt", 0.0, 0.05, 200);
  const TrajectoryInput est = Sampled("est.txt", 0.0, 0.05, 200, Sim3(T));
  EvalOptions o;
  for (AlignmentKind kind : {AlignmentKind::kSE3, AlignmentKind::kFirstFrame}) {
    o.alignment = kind;
    const EvalResult r = Evaluate(ref, est, o);
    EXPECT_LT(r.ate_m.max, 1e-9) << AlignmentName(kind);
    EXPECT_NEAR(r.S_ref_est.scale(), 1.0, 1e-15);
  }
  o.alignment = AlignmentKind::kNone;
  EXPECT_GT(Evaluate(ref, est, o).ate_m.min, 0.1);
}

TEST(Evaluate, PchipResamplesAtReferenceKeysAndCountsDropped) {
  // Reference every 0.1 s on [0, 10]; the estimate only covers [2, 8] at irregular times.
  const TrajectoryInput ref = Sampled("gt.txt", 0.0, 0.1, 101);
  TrajectoryInput est;
  est.name = "est.txt";
  for (int i = 0; i <= 60; ++i) {
    StampedPose p;
    p.t = 2.0 + 0.1 * i + (i % 2 ? 0.03 : 0.0);
    if (i == 60) p.t = 8.0;
    p.T_w_c = Pose(p.t);
    est.poses.push_back(p);
    est.frame_index.push_back(i);
  }
  EvalOptions o;
  o.resample = ResampleKind::kPchip;
  o.alignment = AlignmentKind::kNone;
  o.compute_rpe = false;
  const EvalResult r = Evaluate(ref, est, o);
  EXPECT_EQ(r.pairs + r.dropped_outside_span, 101u);
  EXPECT_EQ(r.pairs, 61u);  // keys 2.0 .. 8.0
  EXPECT_NEAR(r.key.front(), 2.0, 1e-12);
  // A smooth curve sampled densely: the interpolation error is small.
  EXPECT_LT(r.ate_m.max, 2e-3);
  EXPECT_GT(r.ate_m.max, 0.0);
}

TEST(Evaluate, PchipByKeyframeIndexAsTheThesisCompares) {
  // Two runs with keyframes at different frames (thesis §3.2): the reference has keyframes at
  // every 3rd frame, the estimate at frames 1, 5, 9, ...; poses follow the same curve in frame
  // units, so the resampled estimate lies on the reference up to the interpolation error.
  TrajectoryInput ref, est;
  ref.name = "gs_keyframes.txt";
  est.name = "rs_keyframes.txt";
  for (int f = 0; f <= 300; ++f) {
    StampedPose p;
    p.t = 1000.0 + f;  // times are not used when comparing by index
    p.T_w_c = Pose(0.05 * f);
    if (f % 3 == 0) {
      ref.poses.push_back(p);
      ref.frame_index.push_back(f);
    }
    if (f % 4 == 1) {
      est.poses.push_back(p);
      est.frame_index.push_back(f);
    }
  }
  EvalOptions o;
  o.association = AssociationKind::kIndex;
  o.resample = ResampleKind::kPchip;
  o.rpe.unit = DeltaUnit::kFrames;
  const EvalResult r = Evaluate(ref, est, o);
  // Reference frames 0 and 300 lie outside the estimate's frames [1, 297].
  EXPECT_EQ(r.dropped_outside_span, 2u);
  EXPECT_EQ(r.pairs, 99u);
  EXPECT_NEAR(r.S_ref_est.scale(), 1.0, 1e-3);
  EXPECT_LT(r.ate_m.rmse, 5e-3);
  EXPECT_LT(r.hedborg.per_length_m, 5e-3);
  // Without interpolation only the common frames (f ≡ 9 mod 12) are compared.
  o.resample = ResampleKind::kNone;
  EXPECT_EQ(Evaluate(ref, est, o).pairs, 25u);
}

TEST(Evaluate, BadInputNamesTheFile) {
  const TrajectoryInput ref = Sampled("gt.txt", 0.0, 0.1, 50);
  const TrajectoryInput far = Sampled("est.txt", 100.0, 0.1, 50);
  EvalOptions o;
  try {
    Evaluate(ref, far, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "est.txt");
    EXPECT_NE(std::string(e.what()).find("at least 3"), std::string::npos) << e.what();
  }
  TrajectoryInput untimed = Sampled("kitti.txt", 0.0, 1.0, 50);
  untimed.has_times = false;
  EXPECT_THROW(Evaluate(ref, untimed, o), InputError);
  o.association = AssociationKind::kIndex;
  o.rpe.unit = DeltaUnit::kFrames;
  EXPECT_NO_THROW(Evaluate(ref, untimed, o));
  // Collinear estimate for Sim(3).
  TrajectoryInput line = Sampled("line.txt", 0.0, 0.1, 50);
  for (size_t i = 0; i < line.poses.size(); ++i) line.poses[i].T_w_c.translation() = Vec3(i, 0, 0);
  try {
    Evaluate(ref, line, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "line.txt");
  }
}

}  // namespace
}  // namespace rsslam::eval
