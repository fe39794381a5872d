// The residuals' analytic derivatives against central finite differences (double precision,
// smooth analytic images so the interpolation does not blur the comparison), and the trackers'
// vectorised float normal equations against a plain double-precision sum of the same terms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "rsslam/geometry/sim3.h"
#include "rsslam/tracking/depth_pyramid.h"
#include "rsslam/tracking/photometric_model.h"
#include "rsslam/tracking/se3_tracker.h"
#include "rsslam/tracking/sim3_tracker.h"
#include "rsslam/testing/tracking_scene.h"

namespace rsslam {
namespace {

// A smooth analytic "image" with its exact derivatives.
struct WaveImage {
  Sample3 operator()(double u, double v) const {
    Sample3 s;
    s.value = 120.0 + 40.0 * std::sin(0.11 * u + 0.3) * std::cos(0.07 * v) + 0.2 * u;
    s.d_u = 40.0 * 0.11 * std::cos(0.11 * u + 0.3) * std::cos(0.07 * v) + 0.2;
    s.d_v = -40.0 * 0.07 * std::sin(0.11 * u + 0.3) * std::sin(0.07 * v);
    return s;
  }
};
// A smooth analytic inverse-depth map of the other keyframe.
struct WaveDepth {
  Sample3 operator()(double u, double v) const {
    Sample3 s;
    s.value = 0.4 + 0.05 * std::sin(0.05 * u) + 0.03 * std::cos(0.04 * v + 1.0);
    s.d_u = 0.05 * 0.05 * std::cos(0.05 * u);
    s.d_v = -0.03 * 0.04 * std::sin(0.04 * v + 1.0);
    return s;
  }
};

void ExpectClose(double analytic, double numeric, double scale, const char* what, int k) {
  EXPECT_NEAR(analytic, numeric, 1e-6 * std::max(std::abs(analytic), scale)) << what << " " << k;
}

struct PointSetup {
  PinholeCamera cam = testing::TestCamera();
  Vec3 ray, p;
  double idepth = 0.35, var = 2e-4, intensity = 97.0;
  explicit PointSetup(std::mt19937* rng) {
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    ray = Vec3(u(*rng), u(*rng), 1.0);
    p = ray / idepth;
  }
};

TEST(TrackingJacobianTest, PhotometricResidualSE3) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    PointSetup s(&rng);
    std::normal_distribution<double> n(0.0, 0.05);
    const SE3 T(SO3::Exp(Vec3(n(rng), n(rng), n(rng))), Vec3(n(rng), n(rng), n(rng)));
    const double a = 1.1, b = -4.0;
    auto eval = [&](const SE3& T_, double a_, double b_, double idepth_) {
      return EvaluatePhotometric(s.cam, T_.rotationMatrix(), T_.translation(), s.ray / idepth_,
                                 idepth_, s.var, s.intensity, a_, b_, 16.0, 1.0, WaveImage());
    };
    const PhotometricTerm t0 = eval(T, a, b, s.idepth);
    const double scale = t0.jacobian.cwiseAbs().maxCoeff() * 1e-3;
    const double h = 1e-5;
    for (int k = 0; k < 6; ++k) {
      Vec6 d = Vec6::Zero();
      d(k) = h;
      const double fd = (eval(SE3::Exp(d) * T, a, b, s.idepth).residual -
                         eval(SE3::Exp(-d) * T, a, b, s.idepth).residual) / (2 * h);
      ExpectClose(t0.jacobian(k), fd, scale, "pose", k);
    }
    ExpectClose(t0.jacobian(6),
                (eval(T, a + h, b, s.idepth).residual - eval(T, a - h, b, s.idepth).residual) /
                    (2 * h),
                scale, "a", 6);
    ExpectClose(t0.jacobian(7),
                (eval(T, a, b + h, s.idepth).residual - eval(T, a, b - h, s.idepth).residual) /
                    (2 * h),
                scale, "b", 7);
    const double hd = 1e-6;
    const double fd_d = (eval(T, a, b, s.idepth + hd).residual -
                         eval(T, a, b, s.idepth - hd).residual) / (2 * hd);
    ExpectClose(t0.d_residual_d_idepth, fd_d, 1e-3, "idepth", 0);
    // eq. 2.16 with the derivative just checked.
    EXPECT_NEAR(t0.variance, 16.0 + fd_d * fd_d * s.var, 1e-6 * t0.variance);
  }
}

TEST(TrackingJacobianTest, DepthAndPhotometricResidualSim3) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 20; ++trial) {
    PointSetup s(&rng);
    std::normal_distribution<double> n(0.0, 0.05);
    Vec7 z0;
    z0 << n(rng), n(rng), n(rng), n(rng), n(rng), n(rng), 3 * n(rng);
    const Sim3 S = Sim3::Exp(z0);
    const double var_cur = 3e-4;
    auto depth = [&](const Sim3& S_, double idepth_) {
      return EvaluateDepth(s.cam, S_.scale() * S_.rotationMatrix(), S_.translation(),
                           s.ray / idepth_, idepth_, s.var, var_cur, 1.0, WaveDepth());
    };
    auto photo = [&](const Sim3& S_) {
      return EvaluatePhotometric(s.cam, S_.scale() * S_.rotationMatrix(), S_.translation(), s.p,
                                 s.idepth, s.var, s.intensity, 1.0, 0.0, 16.0, 1.0, WaveImage());
    };
    const DepthTerm d0 = depth(S, s.idepth);
    const PhotometricTerm p0 = photo(S);
    const double h = 1e-5;
    for (int k = 0; k < 7; ++k) {
      Vec7 d = Vec7::Zero();
      d(k) = h;
      const double fd = (depth(Sim3::Exp(d) * S, s.idepth).residual -
                         depth(Sim3::Exp(-d) * S, s.idepth).residual) / (2 * h);
      ExpectClose(d0.jacobian(k), fd, 1e-6, "depth residual, ζ", k);
      const double fdp = (photo(Sim3::Exp(d) * S).residual - photo(Sim3::Exp(-d) * S).residual) /
                         (2 * h);
      // The photometric Jacobian has no σ column (k == 6): the projection does not move with σ.
      const double analytic = k < 6 ? p0.jacobian(k) : 0.0;
      ExpectClose(analytic, fdp, p0.jacobian.head<6>().cwiseAbs().maxCoeff() * 1e-3,
                  "photometric residual, ζ", k);
    }
    const double hd = 1e-6;
    const double fd_d =
        (depth(S, s.idepth + hd).residual - depth(S, s.idepth - hd).residual) / (2 * hd);
    ExpectClose(d0.d_residual_d_idepth, fd_d, 1e-6, "depth residual, D_ref", 0);
    EXPECT_NEAR(d0.variance, var_cur + fd_d * fd_d * s.var, 1e-9 * d0.variance);
  }
}

// The tracker's float, vectorised normal equations equal the double-precision sum of the
// per-point model (same bilinear frame samples), to float accuracy: the SSE2 kernel and, where
// the CPU has it, the AVX2 one.
TEST(TrackingJacobianTest, VectorisedNormalEquationsMatchReference) {
  if (!SE3Tracker::Avx2KernelAvailable()) std::printf("no AVX2+FMA here: SSE2 kernel only\n");
  const PinholeCamera cam = testing::TestCamera(160, 120);
  const testing::TestRoom room;
  const SE3 T_w_kf;
  const testing::TestRoom::View kv = room.Render(cam, T_w_kf, 1);
  const DepthMap dm = testing::SemiDenseDepth(kv.image, kv.depth, 6.0f, 0.05f);
  const TrackingReference ref = TrackingReference::Build(kv.image, dm, cam);
  const SE3 T_kf_f(SO3::Exp(Vec3(0.01, 0.02, -0.01)), Vec3(0.03, -0.02, 0.05));
  const testing::TestRoom::View fv = room.Render(cam, T_w_kf * T_kf_f, 1);
  const TrackingFrame frame = TrackingFrame::Build(fv.image, cam, 5);
  for (const int variant : {0, 1, 2, 3}) {
    const bool affine = (variant & 1) != 0, avx2 = (variant & 2) != 0;
    SE3Tracker::Options o;
    o.estimate_affine = affine;
    o.allow_avx2 = avx2;
    SE3Tracker tracker(o);
    const AffineBrightness ab{1.05, -3.0};
    const SE3 T_f_kf = T_kf_f.Inverse();
    for (int lvl = 0; lvl < 3; ++lvl) {
      const TrackingReferenceLevel& rl = ref.level(lvl);
      const TrackingFrameLevel& fl = frame.level(lvl);
      const SE3Tracker::NormalEquations ne = tracker.Evaluate(rl, fl, T_f_kf, ab);
      const int dim = affine ? 8 : 6;
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(dim, dim);
      Eigen::VectorXd g = Eigen::VectorXd::Zero(dim);
      double cost = 0;
      int count = 0, good = 0;
      auto sampler = [&](double u, double v) {
        float s[3];
        fl.Sample(static_cast<float>(u), static_cast<float>(v), s);
        return Sample3{s[0], s[1], s[2]};
      };
      for (int i = 0; i < rl.num_points; ++i) {
        const Vec3 p(rl.x[i], rl.y[i], rl.z[i]);
        const ProjectedPoint pp = ProjectPoint(fl.camera, T_f_kf * p);
        if (!(pp.q.z() > 1e-6 && pp.u > 1 && pp.v > 1 && pp.u < fl.width - 2 &&
              pp.v < fl.height - 2)) {
          continue;
        }
        const PhotometricTerm t = EvaluatePhotometric(
            fl.camera, T_f_kf.rotationMatrix(), T_f_kf.translation(), p, rl.idepth[i],
            rl.idepth_var[i], rl.intensity[i], ab.a, ab.b, o.weights.two_sigma_i_sq, o.weights.var_weight,
            sampler);
        const Sample3 s = sampler(pp.u, pp.v);
        good += t.residual * t.residual <
                        o.weights.max_diff_constant + o.weights.max_diff_grad_mult * (s.d_u * s.d_u + s.d_v * s.d_v)
                    ? 1
                    : 0;
        const double e = std::abs(t.residual) / std::sqrt(t.variance);
        const double wh = e < o.weights.huber_k ? 1.0 : o.weights.huber_k / e;
        const double w = wh / t.variance;
        cost += e < o.weights.huber_k ? 0.5 * e * e : o.weights.huber_k * (e - 0.5 * o.weights.huber_k);
        const Eigen::VectorXd J = t.jacobian.head(dim).transpose();
        H += w * J * J.transpose();
        g += w * J * t.residual;
        ++count;
      }
      ASSERT_GT(count, 100);
      EXPECT_NEAR(ne.num_residuals, count, 2) << "level " << lvl << " avx2 " << avx2;
      EXPECT_NEAR(ne.good, good, 2);
      EXPECT_NEAR(ne.cost_sum, cost, 1e-4 * cost + 1e-3);
      const Eigen::MatrixXd Hf = ne.H.topLeftCorner(dim, dim);
      EXPECT_LT((Hf - H).norm(), 2e-4 * H.norm()) << "level " << lvl << " affine " << affine << " avx2 " << avx2;
      EXPECT_LT((ne.g.head(dim) - g).norm(), 2e-4 * (g.norm() + 1e-3 * std::sqrt(H.norm())))
          << "level " << lvl << " affine " << affine << " avx2 " << avx2;
    }
  }
}

// Sim3Tracker's float, vectorised normal equations (both kernels) equal the double-precision sum
// of the per-point model: the photometric term and the inverse-depth term against the current
// keyframe's map, bilinear where all four neighbours hold a usable estimate.
TEST(TrackingJacobianTest, VectorisedSim3NormalEquationsMatchReference) {
  const PinholeCamera cam = testing::TestCamera(160, 120);
  const testing::TestRoom room;
  const SE3 T_w_ref;
  const testing::TestRoom::View rv = room.Render(cam, T_w_ref, 1);
  const TrackingReference ref = TrackingReference::Build(
      rv.image, testing::SemiDenseDepth(rv.image, rv.depth, 6.0f, 0.05f), cam);
  const SE3 T_ref_cur(SO3::Exp(Vec3(0.01, 0.02, -0.01)), Vec3(0.03, -0.02, 0.05));
  const testing::TestRoom::View cv = room.Render(cam, T_w_ref * T_ref_cur, 1);
  const TrackingFrame cur = TrackingFrame::Build(cv.image, cam, 5);
  // The current keyframe's map in its own scale (idepth × 1.3), with every 7th estimate
  // unusable in a different way, so cells with a missing corner occur.
  DepthMap cur_map = testing::SemiDenseDepth(cv.image, cv.depth, 3.0f, 0.03f);
  for (size_t i = 0; i < cur_map.size(); ++i) {
    cur_map.idepth[i] *= 1.3f;
    cur_map.idepth_var[i] *= 1.69f;
    if (i % 7 == 3) cur_map.idepth_var[i] = i % 2 ? -1.0f : NAN;
  }
  const DepthPyramid depth = DepthPyramid::Build(cur_map, 5);
  // S_cur_ref: T_cur_ref with the scale of the current map.
  const Sim3 S_cur_ref(T_ref_cur.Inverse().so3(), 1.3, 1.3 * T_ref_cur.Inverse().translation());
  for (const bool avx2 : {false, true}) {
    Sim3Tracker::Options o;
    o.allow_avx2 = avx2;
    o.affine = {1.05, -3.0};
    const Sim3Tracker tracker(o);
    for (int lvl = 0; lvl < 3; ++lvl) {
      const TrackingReferenceLevel& rl = ref.level(lvl);
      const TrackingFrameLevel& fl = cur.level(lvl);
      const DepthMap& dl = depth.levels[lvl];
      const Sim3Tracker::NormalEquations ne = tracker.Evaluate(rl, fl, dl, S_cur_ref);
      const Mat3 sR = S_cur_ref.scale() * S_cur_ref.rotationMatrix();
      const Vec3 t = S_cur_ref.translation();
      Mat7 H = Mat7::Zero();
      Vec7 g = Vec7::Zero();
      double cost = 0;
      int photometric = 0, depth_count = 0, good = 0;
      auto sampler = [&](double u, double v) {
        float s[3];
        fl.Sample(static_cast<float>(u), static_cast<float>(v), s);
        return Sample3{s[0], s[1], s[2]};
      };
      auto add = [&](double r, double var, const Vec7& J) {
        const double e = std::abs(r) / std::sqrt(var);
        const double w = (e < o.weights.huber_k ? 1.0 : o.weights.huber_k / e) / var;
        cost += e < o.weights.huber_k ? 0.5 * e * e : o.weights.huber_k * (e - 0.5 * o.weights.huber_k);
        H += w * J * J.transpose();
        g += w * r * J;
      };
      for (int i = 0; i < rl.num_points; ++i) {
        const Vec3 p(rl.x[i], rl.y[i], rl.z[i]);
        const ProjectedPoint pp = ProjectPoint(fl.camera, sR * p + t);
        if (!(pp.q.z() > 1e-6 && pp.u > 1 && pp.v > 1 && pp.u < fl.width - 2 &&
              pp.v < fl.height - 2)) {
          continue;
        }
        const PhotometricTerm ph = EvaluatePhotometric(
            fl.camera, sR, t, p, rl.idepth[i], rl.idepth_var[i], rl.intensity[i], o.affine.a,
            o.affine.b, o.weights.two_sigma_i_sq, o.weights.var_weight, sampler);
        const Sample3 s = sampler(pp.u, pp.v);
        good += ph.residual * ph.residual <
                        o.weights.max_diff_constant + o.weights.max_diff_grad_mult * (s.d_u * s.d_u + s.d_v * s.d_v)
                    ? 1
                    : 0;
        Vec7 Jp = Vec7::Zero();
        Jp.head<6>() = ph.jacobian.head<6>().transpose();
        add(ph.residual, ph.variance, Jp);
        ++photometric;
        // The depth map's bilinear sample where all four corners are usable.
        const int ix = static_cast<int>(pp.u), iy = static_cast<int>(pp.v);
        const int i00 = dl.index(ix, iy), i01 = i00 + 1, i10 = i00 + dl.width, i11 = i10 + 1;
        if (!UsableIdepth(dl, i00) || !UsableIdepth(dl, i01) || !UsableIdepth(dl, i10) ||
            !UsableIdepth(dl, i11)) {
          continue;
        }
        const double fx = pp.u - ix, fy = pp.v - iy;
        auto bilinear = [&](const std::vector<float>& a) {
          return (1 - fy) * ((1 - fx) * a[i00] + fx * a[i01]) +
                 fy * ((1 - fx) * a[i10] + fx * a[i11]);
        };
        Sample3 ds;
        ds.value = bilinear(dl.idepth);
        ds.d_u =
            (1 - fy) * (dl.idepth[i01] - dl.idepth[i00]) + fy * (dl.idepth[i11] - dl.idepth[i10]);
        ds.d_v =
            (1 - fx) * (dl.idepth[i10] - dl.idepth[i00]) + fx * (dl.idepth[i11] - dl.idepth[i01]);
        const DepthTerm dt = EvaluateDepth(fl.camera, sR, t, p, rl.idepth[i], rl.idepth_var[i],
                                           bilinear(dl.idepth_var), o.weights.var_weight,
                                           [&](double, double) { return ds; });
        add(dt.residual, dt.variance, dt.jacobian.transpose());
        ++depth_count;
      }
      ASSERT_GT(photometric, 100) << "level " << lvl;
      ASSERT_GT(depth_count, 50) << "level " << lvl;
      // Missing corners occur (coarser levels average them away).
      if (lvl == 0) {
        ASSERT_LT(depth_count, 0.9 * photometric);
      }
      EXPECT_NEAR(ne.photometric, photometric, 2) << "level " << lvl << " avx2 " << avx2;
      EXPECT_NEAR(ne.depth, depth_count, 2) << "level " << lvl << " avx2 " << avx2;
      EXPECT_NEAR(ne.good, good, 2) << "level " << lvl << " avx2 " << avx2;
      EXPECT_NEAR(ne.cost_sum, cost, 1e-4 * cost + 1e-3) << "level " << lvl << " avx2 " << avx2;
      EXPECT_LT((ne.H - H).norm(), 2e-4 * H.norm()) << "level " << lvl << " avx2 " << avx2;
      EXPECT_LT((ne.g - g).norm(), 2e-4 * (g.norm() + 1e-3 * std::sqrt(H.norm())))
          << "level " << lvl << " avx2 " << avx2;
      // The depth term carries the scale: its column is not empty.
      EXPECT_GT(ne.H(6, 6), 1e-6 * H.norm()) << "level " << lvl;
    }
  }
}

}  // namespace
}  // namespace rsslam
