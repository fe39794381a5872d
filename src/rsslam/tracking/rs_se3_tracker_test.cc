// Rolling-shutter-aware tracking: the projection's derivatives (row dependence included) against
// central finite differences, the tracker's float normal equations against the double model,
// the global-shutter limit against SE3Tracker, and a simulated rolling-shutter frame of the
// fast preset tracked with exact depth.
#include "rsslam/tracking/rs_se3_tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <random>
#include <utility>
#include <vector>

#include "rsslam/sim/sim.h"
#include "rsslam/tracking/rs_projection.h"
#include "rsslam/testing/se3_support.h"
#include "rsslam/testing/tracking_scene.h"

namespace rsslam {
namespace {

using testing::kDeg;
using testing::RotationErrorDeg;
using testing::TranslationError;

RollingShutterTiming Readout(double t_r, RowOrder order = RowOrder::kTopToBottom) {
  RollingShutterTiming t;
  t.readout_s = t_r;
  t.row_order = order;
  return t;
}

// The pixel of the fixed point is the row camera's projection, and its derivatives (through the
// row) match central differences of the converged projection.
TEST(RsProjectionTest, FixedPointAndJacobianMatchFiniteDifferences) {
  const PinholeCamera cam = testing::TestCamera();
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  for (const RowOrder order : {RowOrder::kTopToBottom, RowOrder::kBottomToTop}) {
    const RowTimeModel rows = RowTimeModel::From(Readout(0.03, order), cam);
    for (int trial = 0; trial < 20; ++trial) {
      const SE3 T_f_kf(SO3::Exp(0.05 * Vec3(n(rng), n(rng), n(rng))),
                       0.1 * Vec3(n(rng), n(rng), n(rng)));
      // Up to 1.5 m/s and 3.5 rad/s (200°/s): the fast preset's bursts.
      std::uniform_real_distribution<double> unit(0.0, 1.0);
      const Vec3 v = 1.5 * unit(rng) * Vec3(n(rng), n(rng), n(rng)).normalized();
      const Vec3 w = 3.5 * unit(rng) * Vec3(n(rng), n(rng), n(rng)).normalized();
      const Vec3 p(0.6 * n(rng), 0.4 * n(rng), 2.0 + std::abs(n(rng)));
      const RsProjectedPoint pp = ProjectRs(T_f_kf, v, w, rows, p, 40);
      // Self-consistency: the row time belongs to the row the point lands in, and the point is
      // where the pose of that time puts it.
      EXPECT_NEAR(pp.tau, rows.Tau(pp.yn), 1e-12);
      const SE3 T_f_c = SE3(SO3::Exp(pp.tau * w), pp.tau * v);
      const Vec3 q_direct = T_f_c.Inverse() * (T_f_kf * p);
      EXPECT_LT((q_direct - pp.q).norm(), 1e-12);
      // The tracker's three steps are within 0.02 px of the fixed point, six within 1e-3 px.
      for (const auto& [steps, tol_px] : {std::pair{3, 0.02}, std::pair{6, 1e-3}}) {
        const RsProjectedPoint pk = ProjectRs(T_f_kf, v, w, rows, p, steps);
        EXPECT_LT(std::abs(pk.yn - pp.yn) * cam.fy, tol_px) << steps;
        EXPECT_LT(std::abs(pk.xn - pp.xn) * cam.fx, tol_px) << steps;
      }

      const double h = 1e-6;
      const double scale = pp.d_n_d_theta.cwiseAbs().maxCoeff();
      for (int k = 0; k < 12; ++k) {
        auto eval = [&](double s) {
          Vec6 d = Vec6::Zero();
          Vec3 vv = v, ww = w;
          SE3 T = T_f_kf;
          if (k < 6) {
            d(k) = s;
            T = SE3::Exp(d) * T_f_kf;
          } else if (k < 9) {
            vv(k - 6) += s;
          } else {
            ww(k - 9) += s;
          }
          const RsProjectedPoint q = ProjectRs(T, vv, ww, rows, p, 40);
          return Eigen::Vector2d(q.xn, q.yn);
        };
        const Eigen::Vector2d fd = (eval(h) - eval(-h)) / (2 * h);
        for (int c = 0; c < 2; ++c) {
          EXPECT_NEAR(pp.d_n_d_theta(c, k), fd(c), 1e-6 * std::max(scale, 1e-3))
              << "coordinate " << c << " parameter " << k;
        }
      }
    }
  }
}

// The constant-velocity model's velocity from an anchor frame (the motion prior's target) is
// VelocityBetween's, and its derivative with respect to the tracker's left pose perturbation
// matches central differences.
TEST(RsProjectionTest, AnchoredVelocityAndJacobianMatchFiniteDifferences) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    // Up to ~0.5 rad between the frames: the fast preset's bursts over a few frame intervals.
    const SE3 T_kf_a(SO3::Exp(0.2 * Vec3(n(rng), n(rng), n(rng))),
                     0.2 * Vec3(n(rng), n(rng), n(rng)));
    const SE3 T_kf_f(SO3::Exp(0.2 * Vec3(n(rng), n(rng), n(rng))),
                     0.2 * Vec3(n(rng), n(rng), n(rng)));
    const double dt = 1.0 / 30.0 * (1 + trial % 3);
    const AnchoredVelocity cv = VelocityFromAnchor(T_kf_a.Inverse(), dt, T_kf_f.Inverse());
    EXPECT_LT((cv.nu - VelocityBetween(1.0, T_kf_a, 1.0 + dt, T_kf_f)).norm(), 1e-9);
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k) {
      Vec6 d = Vec6::Zero();
      d(k) = h;
      const Vec6 plus = VelocityFromAnchor(T_kf_a.Inverse(), dt, SE3::Exp(d) * T_kf_f.Inverse()).nu;
      const Vec6 minus =
          VelocityFromAnchor(T_kf_a.Inverse(), dt, SE3::Exp(-d) * T_kf_f.Inverse()).nu;
      const Vec6 fd = (plus - minus) / (2 * h);
      EXPECT_LT((cv.d_nu_d_delta.col(k) - fd).norm(), 1e-6 * (1.0 + fd.norm()))
          << "parameter " << k << " trial " << trial;
    }
  }
}

TEST(RsSE3TrackerTest, PriorTermsMatchFiniteDifferences) {
  RsSE3Tracker::Options o;
  o.rs.velocity_prior_weight_v = 2.0;
  o.rs.velocity_prior_weight_w = 3.0;
  o.rs.motion_prior_weight_v = 50.0;
  o.rs.motion_prior_weight_w = 70.0;
  const RsSE3Tracker tracker(o);
  RsMotionAnchor anchor;
  anchor.T_kf_a = SE3(SO3::Exp(Vec3(0.05, -0.1, 0.02)), Vec3(-0.1, 0.03, 0.2));
  anchor.dt_s = 1.0 / 30.0;
  const SE3 T_f_kf(SO3::Exp(Vec3(-0.02, 0.04, 0.1)), Vec3(0.05, -0.08, 0.01));
  Vec6 nu_prior;
  nu_prior << 0.5, -0.3, 0.2, 1.0, -1.5, 0.4;
  const Vec6 nu_cv = VelocityFromAnchor(anchor.T_kf_a.Inverse(), anchor.dt_s, T_f_kf).nu;
  Vec6 nu_off;
  nu_off << 0.3, 0.2, -0.4, -0.5, 0.8, 0.3;
  auto at = [&](const Vec6& nu, const Vec12& theta) {
    return tracker.Priors(SE3::Exp(theta.head<6>()) * T_f_kf, nu + theta.tail<6>(), nu_prior,
                          anchor);
  };
  const double h = 1e-6;
  // The gradient where neither prior is satisfied.
  const Vec6 nu = nu_cv + nu_off;
  const RsSE3Tracker::PriorTerms p = at(nu, Vec12::Zero());
  EXPECT_GT(p.g.head<6>().norm(), 1.0);  // the motion prior pulls on the pose
  for (int k = 0; k < 12; ++k) {
    Vec12 d = Vec12::Zero();
    d(k) = h;
    const double fd = (at(nu, d).cost - at(nu, -d).cost) / (2 * h);
    EXPECT_NEAR(p.g(k), fd, 1e-5 * (1.0 + std::abs(fd))) << "parameter " << k;
  }
  // The Hessian with the motion prior satisfied and no fixed prior (its Hessian is constant).
  RsSE3Tracker::Options only_motion = o;
  only_motion.rs.velocity_prior_weight_v = only_motion.rs.velocity_prior_weight_w = 0;
  const RsSE3Tracker motion_tracker(only_motion);
  auto motion_at = [&](const Vec12& theta) {
    return motion_tracker.Priors(SE3::Exp(theta.head<6>()) * T_f_kf, nu_cv + theta.tail<6>(),
                                 nu_prior, anchor);
  };
  const RsSE3Tracker::PriorTerms m = motion_at(Vec12::Zero());
  EXPECT_LT(m.cost, 1e-12);
  EXPECT_LT(m.g.norm(), 1e-9);
  for (int k = 0; k < 12; ++k) {
    Vec12 d = Vec12::Zero();
    d(k) = 1e-5;
    const Vec12 fd = (motion_at(d).g - motion_at(-d).g) / 2e-5;
    EXPECT_LT((m.H.col(k) - fd).norm(), 1e-5 * (1.0 + fd.norm())) << "parameter " << k;
  }
  // Without an anchor only the fixed prior is left.
  const RsSE3Tracker::PriorTerms none = tracker.Priors(T_f_kf, nu, nu_prior, RsMotionAnchor{});
  EXPECT_LT(none.g.head<6>().norm(), 1e-12);
  EXPECT_NEAR(none.g(6), 2.0 * (nu(0) - nu_prior(0)), 1e-12);
}

// The row dependence matters: without it (treating τ as fixed) the y Jacobian differs by the
// factor 1 / (1 − b ∂y/∂τ), which for fast rotation about x is several percent.
TEST(RsProjectionTest, RowDependenceChangesTheJacobian) {
  const PinholeCamera cam = testing::TestCamera();
  const RowTimeModel rows = RowTimeModel::From(Readout(0.03), cam);
  const RsProjectedPoint pp =
      ProjectRs(SE3(), Vec3::Zero(), Vec3(3.0, 0.0, 0.0), rows, Vec3(0.1, 0.2, 2.0), 40);
  const RsProjectedPoint fixed_row = ProjectRs(SE3(), Vec3::Zero(), Vec3(3.0, 0.0, 0.0),
                                               RowTimeModel{pp.tau, 0.0}, Vec3(0.1, 0.2, 2.0), 40);
  EXPECT_NEAR(fixed_row.yn, pp.yn, 1e-12);
  EXPECT_GT(std::abs(pp.d_n_d_theta(1, 1) / fixed_row.d_n_d_theta(1, 1) - 1.0), 0.03);
}

// The evaluation tests' scene: a keyframe of the test room with semi-dense depth, a frame a
// small motion away (rendered global shutter: the tests compare evaluations, not the fit), and
// the row times of a 30 ms readout.
struct EvaluationScene {
  EvaluationScene(int width, int height)
      : cam(testing::TestCamera(width, height)),
        kv(room.Render(cam, SE3(), 1)),
        ref(TrackingReference::Build(
            kv.image, testing::SemiDenseDepth(kv.image, kv.depth, 6.0f, 0.05f), cam)),
        T_kf_f(SO3::Exp(Vec3(0.01, 0.02, -0.01)), Vec3(0.03, -0.02, 0.05)),
        frame(TrackingFrame::Build(room.Render(cam, T_kf_f, 1).image, cam, 5)),
        rows(RowTimeModel::From(Readout(0.03), cam)) {}
  const PinholeCamera cam;
  const testing::TestRoom room;
  const testing::TestRoom::View kv;
  const TrackingReference ref;
  const SE3 T_kf_f;
  const TrackingFrame frame;
  const RowTimeModel rows;
};

// The tracker's float pass (the row's point as a polynomial in τ, fixed point in float), in its
// AVX2+FMA build (where the CPU has it) and its baseline build, gives the normal equations of the
// double-precision model, summed plainly.
TEST(RsSE3TrackerTest, NormalEquationsMatchDoubleModel) {
  const EvaluationScene scene(160, 120);
  const TrackingReference& ref = scene.ref;
  const TrackingFrame& frame = scene.frame;
  const RowTimeModel& rows = scene.rows;
  const SE3& T_kf_f = scene.T_kf_f;
  // A hand-held rate (150°/s) and 600°/s, where the row polynomial needs a higher degree.
  Vec6 nu_slow, nu_fast;
  nu_slow << 0.4, -0.2, 0.3, 1.5, -2.0, 0.7;
  nu_fast << 0.4, -0.2, 0.3, 6.0, -8.0, 3.0;
  for (const Vec6& nu : {nu_slow, nu_fast}) {
    for (const auto& [affine, avx2] : {std::pair{false, true}, std::pair{true, true},
                                       std::pair{false, false}, std::pair{true, false}}) {
      RsSE3Tracker::Options o;
      o.base.estimate_affine = affine;
      o.base.allow_avx2 = avx2;
      RsSE3Tracker tracker(o);
      const AffineBrightness ab{1.05, -3.0};
      const SE3 T_f_kf = T_kf_f.Inverse();
      for (int lvl = 0; lvl < 3; ++lvl) {
        const TrackingReferenceLevel& rl = ref.level(lvl);
        const TrackingFrameLevel& fl = frame.level(lvl);
        const RsSE3Tracker::NormalEquations ne = tracker.Evaluate(rl, fl, rows, T_f_kf, nu, ab);
        const int dim = affine ? 14 : 12;
        Eigen::MatrixXd H = Eigen::MatrixXd::Zero(dim, dim);
        Eigen::VectorXd g = Eigen::VectorXd::Zero(dim);
        double cost = 0;
        int count = 0;
        for (int i = 0; i < rl.num_points; ++i) {
          const Vec3 p(rl.x[i], rl.y[i], rl.z[i]);
          const RsProjectedPoint pp = ProjectRs(T_f_kf, nu.head<3>(), nu.tail<3>(), rows, p, 3);
          const double u = fl.camera.fx * pp.xn + fl.camera.cx;
          const double v = fl.camera.fy * pp.yn + fl.camera.cy;
          if (!(pp.q.z() > 1e-6 && u > 1 && v > 1 && u < fl.width - 2 && v < fl.height - 2)) {
            continue;
          }
          float s[3];
          fl.Sample(static_cast<float>(u), static_cast<float>(v), s);
          const double gx = fl.camera.fx * s[1], gy = fl.camera.fy * s[2];
          const double r = ab.a * rl.intensity[i] + ab.b - s[0];
          Eigen::VectorXd J(dim);  // ∂r/∂θ
          J.head<12>() = -(gx * pp.d_n_d_theta.row(0) + gy * pp.d_n_d_theta.row(1)).transpose();
          if (affine) {
            J(12) = rl.intensity[i];
            J(13) = 1.0;
          }
          const Vec3& t = pp.t_c_kf;
          const double drdd =
              (gx * (t.x() - t.z() * pp.xn) + gy * (t.y() - t.z() * pp.yn)) * pp.iz / rl.idepth[i];
          const double var =
              o.base.weights.two_sigma_i_sq + o.base.weights.var_weight * rl.idepth_var[i] * drdd * drdd;
          const double e = std::abs(r) / std::sqrt(var);
          const double w = (e < o.base.weights.huber_k ? 1.0 : o.base.weights.huber_k / e) / var;
          cost += e < o.base.weights.huber_k ? 0.5 * e * e : o.base.weights.huber_k * (e - 0.5 * o.base.weights.huber_k);
          H += w * J * J.transpose();
          g += w * J * r;
          ++count;
        }
        ASSERT_GT(count, 100);
        EXPECT_NEAR(ne.num_residuals, count, 2) << "level " << lvl;
        EXPECT_NEAR(ne.cost_sum, cost, 1e-3 * cost + 1e-3);
        const Eigen::MatrixXd Hf = ne.H.topLeftCorner(dim, dim);
        EXPECT_LT((Hf - H).norm(), 1e-3 * H.norm())
            << "level " << lvl << " affine " << affine << " avx2 " << avx2;
        EXPECT_LT((ne.g.head(dim) - g).norm(), 1e-3 * (g.norm() + 1e-3 * std::sqrt(H.norm())))
            << "level " << lvl << " affine " << affine << " avx2 " << avx2;
      }
    }
  }
}

// Warm start: one step from the rows an evaluation left behind reaches the fixed point as six
// cold steps do (the rows of the previous evaluation are at the fixed point already), while one
// cold step from the zero-motion rows is visibly off.
TEST(RsSE3TrackerTest, WarmStartedRowsReachTheFixedPoint) {
  const EvaluationScene scene(320, 240);
  const TrackingReference& ref = scene.ref;
  const TrackingFrame& frame = scene.frame;
  const RowTimeModel& rows = scene.rows;
  const SE3& T_kf_f = scene.T_kf_f;
  Vec6 nu;
  nu << 0.4, -0.2, 0.3, 1.5, -2.0, 0.7;
  const SE3 T_f_kf = T_kf_f.Inverse();
  const TrackingReferenceLevel& rl = ref.level(0);
  const TrackingFrameLevel& fl = frame.level(0);
  auto tracker = [](int cold, int warm) {
    RsSE3Tracker::Options o;
    o.rs.row_iterations = cold;
    o.rs.warm_row_iterations = warm;
    return RsSE3Tracker(o);
  };
  const RsSE3Tracker::NormalEquations exact = tracker(6, 0).Evaluate(rl, fl, rows, T_f_kf, nu, {});
  AlignedFloats tau(PadToLanes(rl.num_points)), tau_next(tau.size());
  const RsSE3Tracker t31 = tracker(3, 1);
  t31.Evaluate(rl, fl, rows, T_f_kf, nu, {}, {nullptr, tau.data()});
  const RsSE3Tracker::NormalEquations warm =
      t31.Evaluate(rl, fl, rows, T_f_kf, nu, {}, {tau.data(), tau_next.data()});
  const RsSE3Tracker::NormalEquations one = tracker(1, 0).Evaluate(rl, fl, rows, T_f_kf, nu, {});
  auto g_error = [&](const RsSE3Tracker::NormalEquations& ne) {
    return (ne.g.head<12>() - exact.g.head<12>()).norm() / exact.g.head<12>().norm();
  };
  ASSERT_GT(exact.num_residuals, 1000);
  EXPECT_NEAR(warm.cost_sum, exact.cost_sum, 1e-4 * exact.cost_sum);
  EXPECT_LT((warm.H - exact.H).norm(), 1e-4 * exact.H.norm());
  EXPECT_LT(g_error(warm), 1e-3);
  EXPECT_GT(g_error(one), 10 * g_error(warm));
  for (size_t i = 0; i < tau.size(); ++i) ASSERT_TRUE(std::isfinite(tau_next[i])) << i;
}

// t_r = 0: the velocity does not enter the residuals, and the pose is SE3Tracker's.
TEST(RsSE3TrackerTest, GlobalShutterEqualsSE3Tracker) {
  const testing::Keyframe& kf = testing::SharedKeyframe();
  const SE3 T_kf_f(SO3::Exp(Vec3(0.01, 0.03, -0.02)), Vec3(0.04, -0.01, 0.03));
  const TrackingFrame frame = testing::RenderFrame(kf, T_kf_f);
  const SE3 guess = T_kf_f * SE3(SO3::Exp(Vec3(0.01, -0.01, 0.01)), Vec3(0.006, -0.006, 0.006));
  SE3Tracker gs;
  const SE3TrackingResult a = gs.Track(kf.ref, frame, guess);
  RsSE3Tracker rs;
  Vec6 nu;
  nu << 0.1, 0.2, -0.1, 0.5, -0.3, 0.2;
  const RsTrackingResult b = rs.Track(kf.ref, frame, Readout(0.0), guess, nu, nu);
  ASSERT_FALSE(a.lost);
  ASSERT_FALSE(b.tracking.lost);
  EXPECT_LT(TranslationError(a.T_kf_f, b.tracking.T_kf_f), 1e-5);
  EXPECT_LT(RotationErrorDeg(a.T_kf_f, b.tracking.T_kf_f), 1e-4);
  EXPECT_NEAR(a.final_cost, b.tracking.final_cost, 1e-4 * a.final_cost);
  EXPECT_EQ(a.good, b.tracking.good);
  EXPECT_LT((b.velocity - nu).norm(), 1e-9);  // only the prior speaks, and it says ν
  EXPECT_LT(TranslationError(a.T_kf_f, T_kf_f), 2e-3);
}

// The fast preset's trajectory and a 640×480 camera (at 320×240 the pyramid's pixels are too
// coarse for the 2 mm bound even on global-shutter frames' neighbours).
struct FastSequence {
  PinholeCamera cam = testing::TestCamera(640, 480);
  sim::Scene scene;
  sim::ContinuousTrajectory traj;
  double t_r = 0.03, dt = 1.0 / 30.0;
  FastSequence() {
    sim::SceneOptions so;
    so.seed = 11;
    so.texels_per_m = 120.0;
    so.num_threads = 1;
    scene = sim::Scene::Build(so);
    sim::MotionOptions mo;
    mo.preset = sim::MotionPreset::kFast;
    mo.seed = 3;
    mo.duration_s = 4.0;
    traj = sim::MakeTrajectory(mo, scene);
  }
  // Mean velocity over the readout starting at t, in the first row's camera coordinates.
  Vec6 ReadoutVelocity(double t) const {
    const SE3 T_a_b = traj.T_w_c(t).Inverse() * traj.T_w_c(t + t_r);
    Vec6 nu;
    nu << T_a_b.translation() / t_r, T_a_b.so3().Log() / t_r;
    return nu;
  }
};

struct FrameTrack {
  RsTrackingResult aware;
  RsTrackingResult aware_cold;  // every evaluation's rows from cold, six steps (no warm start)
  SE3TrackingResult global;     // SE3Tracker on the same rolling-shutter frame
  SE3 T_kf_f_true;
};

// A global-shutter keyframe at t_f − Δt with exact depth and a rolling-shutter frame at t_f,
// both rendered along T_w_c(t).
struct KeyframeAndFrame {
  SE3 T_w_kf, T_kf_f_true;
  TrackingReference ref;
  TrackingFrame frame;
};
KeyframeAndFrame Render(const FastSequence& seq, const std::function<SE3(double)>& T_w_c,
                        double t_f) {
  sim::RenderOptions ro;
  ro.supersample = 2;
  ro.num_threads = 1;
  const sim::Renderer renderer(seq.scene, seq.cam, ro);
  const SE3 T_w_kf = T_w_c(t_f - seq.dt);
  const sim::RenderedFrame kv = renderer.RenderGlobalShutter(T_w_kf);
  const DepthMap dm = testing::SemiDenseDepth(kv.image, kv.depth, 6.0f);
  return {T_w_kf, T_w_kf.Inverse() * T_w_c(t_f), TrackingReference::Build(kv.image, dm, seq.cam),
          TrackingFrame::Build(renderer.RenderRollingShutter(T_w_c, t_f, seq.t_r), seq.cam, 5)};
}

// That pair tracked from `guess` with the velocity guess and prior `nu` (and the motion prior's
// `anchor`) by a tracker of `options`.
FrameTrack TrackFrame(const FastSequence& seq, const std::function<SE3(double)>& T_w_c, double t_f,
                      const SE3& guess, const Vec6& nu,
                      const RsSE3Tracker::Options& options = RsSE3Tracker::Options(),
                      const RsMotionAnchor& anchor = {}) {
  const KeyframeAndFrame pair = Render(seq, T_w_c, t_f);
  const TrackingReference& ref = pair.ref;
  const TrackingFrame& frame = pair.frame;
  FrameTrack out;
  out.T_kf_f_true = pair.T_kf_f_true;
  RsSE3Tracker tracker(options);
  out.aware = tracker.Track(ref, frame, Readout(seq.t_r), guess, nu, nu, {}, anchor);
  RsSE3Tracker::Options cold = options;
  cold.rs.row_iterations = 6;
  cold.rs.warm_row_iterations = 0;
  out.aware_cold =
      RsSE3Tracker(cold).Track(ref, frame, Readout(seq.t_r), guess, nu, nu, {}, anchor);
  SE3Tracker gs;
  out.global = gs.Track(ref, frame, guess);
  return out;
}

double RelativeError(const Vec3& estimate, const Vec3& truth) {
  return (estimate - truth).norm() / truth.norm();
}

// A rolling-shutter frame of the fast preset in its fastest rotation (a burst), with the exact
// depth of a global-shutter keyframe one frame earlier, tracked from the constant-velocity
// prediction of the two frames before: the first-row pose within 2 mm / 0.1° and the velocity
// (the mean over the readout) within 10 %. The global-shutter tracker on the same frame is far off.
TEST(RsSE3TrackerTest, TracksFastPresetRollingShutterFrame) {
  const FastSequence seq;
  double t_f = seq.dt, best = 0;
  for (double t = 2 * seq.dt; t + seq.t_r < seq.traj.duration_s(); t += seq.dt) {
    const double w = seq.ReadoutVelocity(t).tail<3>().norm();
    if (w > best) {
      best = w;
      t_f = t;
    }
  }
  ASSERT_GT(best, 150 * kDeg);
  auto T_w_c = [&](double t) { return seq.traj.T_w_c(t); };
  const double t_kf = t_f - seq.dt;
  const Vec6 nu_prior = VelocityBetween(t_kf - seq.dt, T_w_c(t_kf - seq.dt), t_kf, T_w_c(t_kf));
  const FrameTrack ft =
      TrackFrame(seq, T_w_c, t_f, PoseAtRowTime(SE3(), nu_prior, seq.dt), nu_prior);
  const Vec6 nu_true = seq.ReadoutVelocity(t_f);
  ASSERT_FALSE(ft.aware.tracking.lost) << ToString(ft.aware.tracking.loss);
  const double e_t = TranslationError(ft.aware.tracking.T_kf_f, ft.T_kf_f_true);
  const double e_r = RotationErrorDeg(ft.aware.tracking.T_kf_f, ft.T_kf_f_true);
  const double e_v = RelativeError(ft.aware.velocity.head<3>(), nu_true.head<3>());
  const double e_w = RelativeError(ft.aware.velocity.tail<3>(), nu_true.tail<3>());
  std::printf(
      "fast RS frame at t = %.3f s, |w| = %.0f deg/s, |v| = %.2f m/s: %.2f mm %.3f deg, "
      "velocity errors v %.1f %% w %.1f %% (prior: v %.1f %% w %.1f %%)\n",
      t_f, nu_true.tail<3>().norm() / kDeg, nu_true.head<3>().norm(), 1e3 * e_t, e_r, 100 * e_v,
      100 * e_w, 100 * RelativeError(nu_prior.head<3>(), nu_true.head<3>()),
      100 * RelativeError(nu_prior.tail<3>(), nu_true.tail<3>()));
  EXPECT_LT(e_t, 2e-3);
  EXPECT_LT(e_r, 0.1);
  EXPECT_LT(e_v, 0.1);
  EXPECT_LT(e_w, 0.1);
  const double g_t = TranslationError(ft.global.T_kf_f, ft.T_kf_f_true);
  const double g_r = RotationErrorDeg(ft.global.T_kf_f, ft.T_kf_f_true);
  std::printf("global-shutter tracker on the same frame: %.2f mm %.3f deg\n", 1e3 * g_t, g_r);
  EXPECT_GT(g_t, 10 * e_t);
  // The warm-started rows (one step per evaluation) track as six cold steps do.
  ASSERT_FALSE(ft.aware_cold.tracking.lost);
  const double c_t = TranslationError(ft.aware.tracking.T_kf_f, ft.aware_cold.tracking.T_kf_f);
  const double c_r = RotationErrorDeg(ft.aware.tracking.T_kf_f, ft.aware_cold.tracking.T_kf_f);
  const double c_w = RelativeError(ft.aware.velocity.tail<3>(), ft.aware_cold.velocity.tail<3>());
  std::printf("warm-started vs cold rows: %.4f mm %.5f deg, w %.3f %%\n", 1e3 * c_t, c_r,
              100 * c_w);
  EXPECT_LT(c_t, 0.1e-3);
  EXPECT_LT(c_r, 0.005);
  EXPECT_LT(c_w, 0.01);
}

// The same frame's pose and velocity, but rendered with motion that is exactly the model's
// (constant velocity over the readout): what is left is the estimator's own error.
TEST(RsSE3TrackerTest, RecoversExactConstantVelocityMotion) {
  const FastSequence seq;
  const double t_f = 3.233;
  const Vec6 nu_true = seq.ReadoutVelocity(t_f);
  const SE3 T_w_f = seq.traj.T_w_c(t_f);
  auto T_w_c = [&](double t) { return PoseAtRowTime(T_w_f, nu_true, t - t_f); };
  Vec6 nu_guess = nu_true;
  nu_guess.head<3>() *= 1.15;  // a prediction 15 % / 10 % off
  nu_guess.tail<3>() *= 0.9;
  const SE3 T_kf_f = T_w_c(t_f - seq.dt).Inverse() * T_w_f;
  const FrameTrack ft = TrackFrame(
      seq, T_w_c, t_f, T_kf_f * SE3(SO3::Exp(Vec3(0.01, -0.005, 0.0)), Vec3(0.004, 0.0, -0.003)),
      nu_guess);
  ASSERT_FALSE(ft.aware.tracking.lost);
  EXPECT_LT(TranslationError(ft.aware.tracking.T_kf_f, ft.T_kf_f_true), 0.5e-3);
  EXPECT_LT(RotationErrorDeg(ft.aware.tracking.T_kf_f, ft.T_kf_f_true), 0.02);
  EXPECT_LT(RelativeError(ft.aware.velocity.head<3>(), nu_true.head<3>()), 0.05);
  EXPECT_LT(RelativeError(ft.aware.velocity.tail<3>(), nu_true.tail<3>()), 0.01);
}

// The motion prior couples the velocity to the pose: with exact constant-velocity motion the
// motion from the keyframe (the anchor, one frame interval before) to the true pose is the true
// velocity. From a velocity guess 40 % / 30 % off, a strong motion prior (no prior towards the
// guess) tracks the pose as well as the data alone, and its velocity is close to the truth and
// agrees with its pose several times better than the data alone make it. (How close the data
// alone come to the true velocity depends on float rounding: ω 0.14 % off with GCC, 0.036 % with
// Clang, so it is not compared.)
// Exact constant-velocity motion through a fast frame, a velocity guess 40 % / 30 % off, a pose
// guess 0.6° / 5 mm off, the keyframe (one frame interval back) as the motion anchor, and a strong
// motion prior (1e5) with no prior towards the guess.
struct AnchoredCase {
  FastSequence seq;
  double t_f = 3.233;
  Vec6 nu_true = seq.ReadoutVelocity(t_f);
  SE3 T_w_f = seq.traj.T_w_c(t_f);
  std::function<SE3(double)> T_w_c = [this](double t) {
    return PoseAtRowTime(T_w_f, nu_true, t - t_f);
  };
  Vec6 nu_guess = (Vec6() << 1.4 * nu_true.head<3>(), 0.7 * nu_true.tail<3>()).finished();
  SE3 guess = T_w_c(t_f - seq.dt).Inverse() * T_w_f *
              SE3(SO3::Exp(Vec3(0.01, -0.005, 0.0)), Vec3(0.004, 0.0, -0.003));
  RsMotionAnchor anchor = [this] {
    RsMotionAnchor a;  // the keyframe
    a.dt_s = seq.dt;
    return a;
  }();
  RsSE3Tracker::Options options = [] {
    RsSE3Tracker::Options o;
    o.rs.velocity_prior_weight_v = o.rs.velocity_prior_weight_w = 0;
    o.rs.motion_prior_weight_v = o.rs.motion_prior_weight_w = 1e5;
    return o;
  }();
  FrameTrack Track(const RsSE3Tracker::Options& o) const {
    return TrackFrame(seq, T_w_c, t_f, guess, nu_guess, o, anchor);
  }
};

TEST(RsSE3TrackerTest, MotionPriorTiesVelocityToPose) {
  const AnchoredCase c;
  const FrameTrack ft = c.Track(c.options);
  ASSERT_FALSE(ft.aware.tracking.lost);
  EXPECT_LT(TranslationError(ft.aware.tracking.T_kf_f, ft.T_kf_f_true), 0.5e-3);
  EXPECT_LT(RotationErrorDeg(ft.aware.tracking.T_kf_f, ft.T_kf_f_true), 0.02);
  // Below what the data alone reach (0.86 % / 0.14 % when measured).
  EXPECT_LT(RelativeError(ft.aware.velocity.head<3>(), c.nu_true.head<3>()), 0.005);
  EXPECT_LT(RelativeError(ft.aware.velocity.tail<3>(), c.nu_true.tail<3>()), 0.0008);
  const Vec6 nu_cv = VelocityBetween(0.0, SE3(), c.seq.dt, ft.aware.tracking.T_kf_f);
  EXPECT_LT((ft.aware.velocity - nu_cv).norm(), 1e-3 * c.nu_true.norm());
  // The data alone (the default weak prior towards the guess) leave velocity and pose further
  // apart: |ν − ν_cv| 1.66e-2 against 2.15e-3 with GCC, 5.40e-3 against 1.74e-3 with Clang.
  const FrameTrack data = TrackFrame(c.seq, c.T_w_c, c.t_f, c.guess, c.nu_guess);
  ASSERT_FALSE(data.aware.tracking.lost);
  const Vec6 data_nu_cv = VelocityBetween(0.0, SE3(), c.seq.dt, data.aware.tracking.T_kf_f);
  EXPECT_GT((data.aware.velocity - data_nu_cv).norm(), 2 * (ft.aware.velocity - nu_cv).norm());
  std::printf(
      "velocity errors with the motion prior: v %.3f %% w %.3f %%, |nu - nu_cv| %.2e; "
      "data alone: v %.3f %% w %.3f %%, |nu - nu_cv| %.2e\n",
      100 * RelativeError(ft.aware.velocity.head<3>(), c.nu_true.head<3>()),
      100 * RelativeError(ft.aware.velocity.tail<3>(), c.nu_true.tail<3>()),
      (ft.aware.velocity - nu_cv).norm(),
      100 * RelativeError(data.aware.velocity.head<3>(), c.nu_true.head<3>()),
      100 * RelativeError(data.aware.velocity.tail<3>(), c.nu_true.tail<3>()),
      (data.aware.velocity - data_nu_cv).norm());
}

// A raw rolling-shutter keyframe (map/keyframe_rows.h): its rows rendered along a constant
// velocity and its exact depth of each row's camera. With its row cameras (R2) its points are
// where the scene is, and a rolling-shutter frame of the fast preset is tracked as well as
// against a global-shutter keyframe; read as a global-shutter image (every row at the first
// row's pose) its points are bent by the keyframe's own readout and the pose is far off.
TEST(RsSE3TrackerTest, RawKeyframeTrackedWithItsRowCameras) {
  const FastSequence seq;
  const double t_f = 3.233, t_kf = t_f - seq.dt;
  const Vec6 nu_true = seq.ReadoutVelocity(t_f);
  const SE3 T_w_f = seq.traj.T_w_c(t_f);
  auto T_w_c = [&](double t) { return PoseAtRowTime(T_w_f, nu_true, t - t_f); };
  sim::RenderOptions ro;
  ro.supersample = 2;
  ro.num_threads = 1;
  const sim::Renderer renderer(seq.scene, seq.cam, ro);
  const RollingShutterTiming timing = Readout(seq.t_r);
  std::vector<SE3> kf_rows;
  for (int r = 0; r < seq.cam.height; ++r) {
    kf_rows.push_back(T_w_c(timing.RowTime(t_kf, r, seq.cam.height)));
  }
  const sim::RenderedFrame raw_kf = renderer.RenderRows(kf_rows, sim::FrameEffects());
  const sim::RenderedFrame gs_kf = renderer.RenderGlobalShutter(T_w_c(t_kf));
  // The keyframe's velocity in its first-row camera: the model's motion over its readout.
  const SE3 T_kf_end = T_w_c(t_kf).Inverse() * T_w_c(t_kf + seq.t_r);
  KeyframeRowMotion rows;
  rows.velocity << T_kf_end.translation() / seq.t_r, T_kf_end.so3().Log() / seq.t_r;
  rows.timing = timing;
  // Depth along each row camera's ray (the renderer's per-row z-depth).
  const DepthMap raw_dm = testing::SemiDenseDepth(raw_kf.image, raw_kf.depth, 6.0f);
  const TrackingReference with_rows =
      TrackingReference::Build(raw_kf.image, raw_dm, seq.cam, TrackingReference::Options(), rows);
  const TrackingReference as_gs = TrackingReference::Build(raw_kf.image, raw_dm, seq.cam);
  const TrackingReference gs = TrackingReference::Build(
      gs_kf.image, testing::SemiDenseDepth(gs_kf.image, gs_kf.depth, 6.0f), seq.cam);
  // Level 0's points are the row cameras' back-projections (R2) and project back onto their
  // pixels with the row-time fixed point (R3).
  const KeyframeRows level0(rows, seq.cam, seq.cam);
  const TrackingReferenceLevel& l0 = with_rows.level(0);
  ASSERT_GT(l0.num_points, 1000);
  double max_px = 0;
  for (int i = 0; i < l0.num_points; i += 37) {
    const KeyframeRows::Projection p = level0.Project(Vec3(l0.x[i], l0.y[i], l0.z[i]), 6);
    const double u = seq.cam.fx * as_gs.level(0).x[i] / as_gs.level(0).z[i] + seq.cam.cx;
    const double v = seq.cam.fy * as_gs.level(0).y[i] / as_gs.level(0).z[i] + seq.cam.cy;
    max_px = std::max(max_px, std::hypot(p.u - u, p.v - v));
  }
  EXPECT_LT(max_px, 1e-2);

  const TrackingFrame frame =
      TrackingFrame::Build(renderer.RenderRollingShutter(T_w_c, t_f, seq.t_r), seq.cam, 5);
  const SE3 T_kf_f_true = T_w_c(t_kf).Inverse() * T_w_f;
  const SE3 guess = T_kf_f_true * SE3(SO3::Exp(Vec3(0.01, -0.005, 0.0)), Vec3(0.004, 0.0, -0.003));
  Vec6 nu_guess = nu_true;
  nu_guess.head<3>() *= 1.15;
  nu_guess.tail<3>() *= 0.9;
  RsSE3Tracker tracker;
  struct Error {
    double t_mm, r_deg;
  };
  auto track = [&](const TrackingReference& ref) {
    const RsTrackingResult r = tracker.Track(ref, frame, timing, guess, nu_guess, nu_guess);
    EXPECT_FALSE(r.tracking.lost);
    return Error{1e3 * TranslationError(r.tracking.T_kf_f, T_kf_f_true),
                 RotationErrorDeg(r.tracking.T_kf_f, T_kf_f_true)};
  };
  const Error e_rows = track(with_rows), e_as_gs = track(as_gs), e_gs = track(gs);
  std::printf(
      "raw keyframe with row cameras %.3f mm %.4f deg; read as global shutter %.3f mm %.4f "
      "deg; global-shutter keyframe %.3f mm %.4f deg\n",
      e_rows.t_mm, e_rows.r_deg, e_as_gs.t_mm, e_as_gs.r_deg, e_gs.t_mm, e_gs.r_deg);
  EXPECT_LT(e_rows.t_mm, 2 * e_gs.t_mm + 0.2);
  EXPECT_LT(e_rows.r_deg, 2 * e_gs.r_deg + 0.01);
  EXPECT_GT(e_as_gs.t_mm, 5 * e_rows.t_mm);
}

}  // namespace
}  // namespace rsslam
