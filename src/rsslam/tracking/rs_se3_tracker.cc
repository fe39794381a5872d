#include "rsslam/tracking/rs_se3_tracker.h"

#include <Eigen/Cholesky>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
// The AVX2+FMA build of the kernel is chosen at run time (SE3Tracker::Avx2KernelAvailable), so
// the build keeps the baseline x86-64 flags.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define RSSLAM_RS_AVX2 1
#include <immintrin.h>
#else
#define RSSLAM_RS_AVX2 0
#endif
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>

#include "rsslam/tracking/levenberg_marquardt.h"
#include "rsslam/tracking/point_kernel_inputs.h"
#include "rsslam/util/error.h"

namespace rsslam {

void RsSE3Tracker::Options::Check() const {
  base.Check();
  CheckOptionRanges(rs, "rs.");
}

RsSE3Tracker::RsSE3Tracker() : RsSE3Tracker(Options()) {}
RsSE3Tracker::RsSE3Tracker(const Options& options) : options_(options) { options_.Check(); }

void RsSE3Tracker::SetMaxFinalCost(double max_final_cost) {
  if (!(max_final_cost > 0)) throw InputError("", 0, "max_final_cost must be > 0");
  options_.base.loss.max_final_cost = max_final_cost;
}

namespace {

// Bounds of the kernel's row-time polynomial (rs_se3_kernel.inc): degree ≤ kRsMaxDegree, and the
// row rotations' θ = τ|ω| ≤ 1 (the kernel's Rodrigues series; 1270°/s over the 45 ms the clamped
// rows span at t_r = 30 ms). Beyond it (only a diverging step gets there) the evaluation reports
// a non-finite cost, which the driver rejects.
constexpr int kRsMaxDegree = 9;
constexpr double kMaxRowTheta = 1.0;
// Truncation of the row polynomial: relative position error ≤ this (5e-4 px at f = 500).
constexpr double kRowPolynomialTolerance = 1e-6;
constexpr int kRsChunk = 128;

// Everything one evaluation of a level reads, in float: the points, samples and photometric
// model (PointKernelInputs) and the row-time warp.
struct RsKernelInputs : PointKernelInputs {
  // The point in its row's camera as a polynomial in the row time τ (rs_projection.h's
  // q(τ) = Exp(−τω)(q₀ − τv), q₀ = R p + t, expanded in τ):
  //   q(τ) = Σ_k τ^k (A_k p + b_k),  A_0 = R, b_0 = t,
  //   A_k = (−1)^k / k! W^k R,  b_k = (−1)^k (W^k t / k! + W^(k−1) v / (k−1)!),  W = [ω]×,
  // truncated at `degree` (Evaluate picks it from the largest |τ ω| of the level's rows).
  float A[kRsMaxDegree + 1][3][3], b[kRsMaxDegree + 1][3];
  int degree;
  float v[3], w[3];              // velocity ν = (v, ω)
  float w_x_v[3], w_x_w_x_v[3];  // ω × v, ω × (ω × v)
  float w_sq;                    // |ω|²
  float ra, rb;                  // τ = ra + rb y_n
  float tau_lo, tau_hi;          // τ is clamped to the rows from −½ to 1½ image heights
  int iterations;                // fixed-point steps on the row
  const float* tau_from;         // start rows (warm start), or nullptr: the zero-motion rows
  float* tau_to;                 // where the next step would go, or nullptr
  float a, b_affine;             // affine brightness
};

template <int N>
struct RsKernelSums {
  static constexpr int kNumH = N * (N + 1) / 2;
  double h[kNumH] = {}, g[N] = {};  // Σ w J'J'ᵀ, Σ w J' r with J' = −∂r/∂θ
  double cost = 0, r2 = 0, i = 0, i2 = 0;
  int num = 0, good = 0;
};

// The kernel's lane types (GCC / Clang vector extensions). A 32-byte generic vector without AVX
// is split by the compiler with poor code, so the baseline build runs 4 lanes.
typedef float F4 __attribute__((vector_size(16)));
typedef int I4 __attribute__((vector_size(16)));
typedef float F8 __attribute__((vector_size(32)));
typedef int I8 __attribute__((vector_size(32)));
typedef double D4 __attribute__((vector_size(32)));
typedef double D8 __attribute__((vector_size(64)));
static_assert(kTrackingLanes % 8 == 0, "lane blocks hold whole vectors of either build");

// Passing 32-byte vectors by value changes the ABI without AVX; the helpers are always inlined.
// (For the rest of the file: GCC reports it at the end of the translation unit.)
#pragma GCC diagnostic ignored "-Wpsabi"

namespace baseline {
#define RSSLAM_RS_FN __attribute__((always_inline)) inline
#define RSSLAM_RS_KERNEL __attribute__((noinline))
using FV = F4;
using IV = I4;
using DV = D4;
constexpr int kLanes = 4;
RSSLAM_RS_FN FV RsSqrt(FV a) {
#if defined(__SSE2__)
  return (FV)_mm_sqrt_ps((__m128)a);
#else
  for (int k = 0; k < kLanes; ++k) a[k] = std::sqrt(a[k]);
  return a;
#endif
}
#include "rsslam/tracking/rs_se3_kernel.inc"
#undef RSSLAM_RS_FN
#undef RSSLAM_RS_KERNEL
}  // namespace baseline

#if RSSLAM_RS_AVX2
namespace avx2 {
#define RSSLAM_RS_FN __attribute__((always_inline, target("avx2,fma"))) inline
#define RSSLAM_RS_KERNEL __attribute__((noinline, target("avx2,fma")))
using FV = F8;
using IV = I8;
using DV = D8;
constexpr int kLanes = 8;
RSSLAM_RS_FN FV RsSqrt(FV a) { return (FV)_mm256_sqrt_ps((__m256)a); }
#include "rsslam/tracking/rs_se3_kernel.inc"
#undef RSSLAM_RS_FN
#undef RSSLAM_RS_KERNEL
}  // namespace avx2
#endif

template <int N>
void RunRsKernel(bool use_avx2, const RsKernelInputs& in, RsKernelSums<N>* out) {
#if RSSLAM_RS_AVX2
  if (use_avx2) return avx2::RunRsKernel<N>(in, out);
#endif
  (void)use_avx2;
  baseline::RunRsKernel<N>(in, out);
}

template <int N>
void ToNormalEquations(const RsKernelSums<N>& s, RsSE3Tracker::NormalEquations* ne) {
  ne->H.setZero();
  ne->g.setZero();
  int m = 0;
  for (int p = 0; p < N; ++p) {
    ne->g(p) = -s.g[p];  // g = Σ w J r with J = −J'
    for (int q = p; q < N; ++q) {
      ne->H(p, q) = s.h[m];
      ne->H(q, p) = s.h[m];
      ++m;
    }
  }
  ne->cost_sum = s.cost;
  ne->num_residuals = s.num;
  ne->good = s.good;
  ne->bad = s.num - s.good;
}

bool Finite(const SE3& T) {
  return T.translation().allFinite() && T.so3().quaternion().coeffs().allFinite();
}

// The velocity ν = (v, ω) and the row-time model, in float, for the kernel's step on the row.
void SetVelocityInputs(const Vec3& v, const Vec3& w, const RowTimeModel& rows, RsKernelInputs* in) {
  const Vec3 w_x_v = w.cross(v), w_x_w_x_v = w.cross(w_x_v);
  for (int r = 0; r < 3; ++r) {
    in->v[r] = static_cast<float>(v(r));
    in->w[r] = static_cast<float>(w(r));
    in->w_x_v[r] = static_cast<float>(w_x_v(r));
    in->w_x_w_x_v[r] = static_cast<float>(w_x_w_x_v(r));
  }
  in->w_sq = static_cast<float>(w.squaredNorm());
  in->ra = static_cast<float>(rows.a);
  in->rb = static_cast<float>(rows.b);
}

// τ over the rows from half an image above to half an image below the frame: points that
// iterate further are outside the image anyway. Returns the largest |τ| of that range.
double SetRowTimeRange(const TrackingFrameLevel& frame, const RowTimeModel& rows,
                       RsKernelInputs* in) {
  const double yn_a = (-0.5 * frame.height - frame.camera.cy) / frame.camera.fy;
  const double yn_b = (1.5 * frame.height - frame.camera.cy) / frame.camera.fy;
  const double tau_a = rows.Tau(yn_a), tau_b = rows.Tau(yn_b);
  in->tau_lo = static_cast<float>(std::min(tau_a, tau_b));
  in->tau_hi = static_cast<float>(std::max(tau_a, tau_b));
  return std::max(std::abs(tau_a), std::abs(tau_b));
}

// The row polynomial's degree K: its remainder, relative to a point at unit distance, is at
// most θ^(K+1)/(K+1)! e^θ (rotation) + τ|v| θ^K/K! e^θ (translation), θ = max|τ| |ω|.
int RowPolynomialDegree(double theta, double tau_v) {
  const double e_theta = std::exp(theta);
  int degree = 1;
  for (double rot = theta * theta / 2, trans = theta;
       degree < kRsMaxDegree && (rot + tau_v * trans) * e_theta > kRowPolynomialTolerance;) {
    ++degree;
    rot *= theta / (degree + 1);
    trans *= theta / degree;
  }
  return degree;
}

// The coefficients A_k, b_k (RsKernelInputs) of the point's row-time polynomial up to
// in->degree, from W^k R, W^k t and W^(k−1) v built up one cross product at a time.
void SetRowPolynomial(const SE3& T_f_kf, const Vec3& v, const Vec3& w, RsKernelInputs* in) {
  Mat3 Wk_R = T_f_kf.rotationMatrix();  // W^k R
  Vec3 Wk_t = T_f_kf.translation();     // W^k t
  Vec3 Wk1_v = v;                       // W^(k−1) v
  double inv_fact = 1.0;                // 1 / k!
  for (int k = 0; k <= in->degree; ++k) {
    const double sign = k % 2 == 0 ? 1.0 : -1.0;
    Vec3 bk = sign * inv_fact * Wk_t;
    if (k >= 1) bk += sign * inv_fact * k * Wk1_v;  // 1/(k−1)! = k/k!
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) in->A[k][r][c] = static_cast<float>(sign * inv_fact * Wk_R(r, c));
      in->b[k][r] = static_cast<float>(bk(r));
    }
    if (k >= 1) Wk1_v = w.cross(Wk1_v);
    for (int c = 0; c < 3; ++c) Wk_R.col(c) = w.cross(Vec3(Wk_R.col(c)));
    Wk_t = w.cross(Wk_t);
    inv_fact /= k + 1;
  }
}

// The kernel's sums that residual_to_contrast is made of: Σ r², Σ I_kf, Σ I_kf².
struct ContrastSums {
  double r2 = 0, i = 0, i2 = 0;
};

// Runs the kernel of the evaluation's dimension into ne.
ContrastSums RunKernelInto(bool use_avx2, const RsKernelInputs& in,
                           RsSE3Tracker::NormalEquations* ne) {
  ContrastSums sums;
  auto run = [&](auto dim) {
    constexpr int kDim = decltype(dim)::value;
    RsKernelSums<kDim> s;
    RunRsKernel<kDim>(use_avx2, in, &s);
    ToNormalEquations(s, ne);
    sums.r2 = s.r2, sums.i = s.i, sums.i2 = s.i2;
  };
  if (ne->dim == 12) {
    run(std::integral_constant<int, 12>());
  } else {
    run(std::integral_constant<int, 14>());
  }
  return sums;
}

// The mean squared residual over twice the reference's contrast variance in the frame's
// brightness (NormalEquations::residual_to_contrast).
void SetResidualToContrast(const ContrastSums& s, double affine_a,
                           RsSE3Tracker::NormalEquations* ne) {
  const int m = ne->num_residuals;
  if (m <= 1) return;
  const double mean_i = s.i / m;
  const double contrast_var = std::max(0.0, s.i2 / m - mean_i * mean_i) * affine_a * affine_a;
  ne->residual_to_contrast = contrast_var > 0 ? (s.r2 / m) / (2.0 * contrast_var)
                                              : std::numeric_limits<double>::infinity();
}

}  // namespace

RsSE3Tracker::NormalEquations RsSE3Tracker::Evaluate(const TrackingReferenceLevel& ref,
                                                     const TrackingFrameLevel& frame,
                                                     const RowTimeModel& rows, const SE3& T_f_kf,
                                                     const Vec6& velocity,
                                                     const AffineBrightness& affine,
                                                     const RowTimes& row_times) const {
  RSSLAM_CHECK(!frame.empty());
  const SE3Tracker::Options& o = options_.base;
  RsKernelInputs in;
  SetPointKernelInputs(ref, frame, o, &in);
  const Vec3 v = velocity.head<3>(), w = velocity.tail<3>();
  SetVelocityInputs(v, w, rows, &in);
  const double tau_abs = SetRowTimeRange(frame, rows, &in);
  const double theta = tau_abs * w.norm();
  NormalEquations ne;
  ne.dim = o.estimate_affine ? 14 : 12;
  if (!(theta <= kMaxRowTheta) || !v.allFinite()) {
    ne.cost_sum = std::numeric_limits<double>::infinity();
    return ne;
  }
  in.degree = RowPolynomialDegree(theta, tau_abs * v.norm());
  SetRowPolynomial(T_f_kf, v, w, &in);
  in.tau_from = row_times.from;
  in.tau_to = row_times.to;
  in.iterations = row_times.from != nullptr ? std::max(1, options_.rs.warm_row_iterations)
                                            : options_.rs.row_iterations;
  in.a = static_cast<float>(affine.a);
  in.b_affine = static_cast<float>(affine.b);
  const bool use_avx2 = o.allow_avx2 && SE3Tracker::Avx2KernelAvailable();
  SetResidualToContrast(RunKernelInto(use_avx2, in, &ne), affine.a, &ne);
  return ne;
}

AnchoredVelocity RsSE3Tracker::MotionTarget(const SE3& T_f_kf, const RsMotionAnchor& anchor) const {
  return VelocityFromAnchor(anchor.T_kf_a.Inverse(), anchor.dt_s, T_f_kf);
}

RsSE3Tracker::PriorTerms RsSE3Tracker::Priors(const SE3& T_f_kf, const Vec6& velocity,
                                              const Vec6& velocity_prior,
                                              const RsMotionAnchor& anchor) const {
  PriorTerms p;
  // Towards the fixed prediction: e = ν − ν_prior, ∂e/∂θ = [0, I].
  Vec6 w;
  w << Vec3::Constant(options_.rs.velocity_prior_weight_v),
      Vec3::Constant(options_.rs.velocity_prior_weight_w);
  const Vec6 e = velocity - velocity_prior;
  p.cost = 0.5 * (w.array() * e.array().square()).sum();
  p.H.diagonal().tail<6>() = w;
  p.g.tail<6>() = w.cwiseProduct(e);
  // Coupled to the pose: e = ν − ν_cv(T_f_kf), ∂e/∂θ = [−∂ν_cv/∂δ, I].
  const bool motion =
      options_.rs.motion_prior_weight_v > 0 || options_.rs.motion_prior_weight_w > 0;
  if (anchor.dt_s > 0 && motion) {
    Vec6 wm;
    wm << Vec3::Constant(options_.rs.motion_prior_weight_v),
        Vec3::Constant(options_.rs.motion_prior_weight_w);
    const AnchoredVelocity cv = MotionTarget(T_f_kf, anchor);
    const Vec6 em = velocity - cv.nu;
    Eigen::Matrix<double, 6, 12> J;
    J << -cv.d_nu_d_delta, Mat6::Identity();
    for (int blk = 0; blk < 2; ++blk) {
      const double e_norm = em.segment<3>(3 * blk).norm();
      p.cost += 0.5 * wm(3 * blk) * e_norm * e_norm;
    }
    p.H += J.transpose() * wm.asDiagonal() * J;
    p.g += J.transpose() * wm.cwiseProduct(em);
  }
  return p;
}

namespace {

// RsSE3Tracker's parameters for the shared Levenberg–Marquardt driver (levenberg_marquardt.h):
// θ = (δ of T_f_kf, left perturbation; δν additive[; a, b]), and the priors
// (RsSE3Tracker::Priors: towards ν_prior, and coupled to the pose through the anchor) added to
// the data's normal equations and cost. With a motion anchor the velocity is estimated relative
// to the motion prior's target, ν = ν_tgt(T_f_kf) + Δ: the same minimum, better-scaled steps
// under a stiff prior (H ← Mᵀ H M, g ← Mᵀ g, M = [I, 0; ∂ν_tgt/∂δ, I]).
class RsProblem {
 public:
  static constexpr int kMaxDim = 14;
  RsProblem(const RsSE3Tracker& tracker, const TrackingReference& reference,
            const TrackingFrame& frame, const RowTimeModel& rows, const SE3& T_f_kf, const Vec6& nu,
            const Vec6& nu_prior, const AffineBrightness& ab, const RsMotionAnchor& anchor)
      : tracker_(tracker),
        reference_(reference),
        frame_(frame),
        rows_(rows),
        T_f_kf_(T_f_kf),
        nu_(nu),
        nu_prior_(nu_prior),
        ab_(ab),
        anchor_(anchor) {
    const PinholeCamera& cam = frame.level(0).camera;
    tau_max_ = std::max(std::abs(rows.Tau(-cam.cy / cam.fy)),
                        std::abs(rows.Tau((cam.height - cam.cy) / cam.fy)));
    const RsSE3TrackerParams& o = tracker.options().rs;
    relative_ = anchor.dt_s > 0 && (o.motion_prior_weight_v > 0 || o.motion_prior_weight_w > 0);
  }

  int Dim() const { return tracker_.options().base.estimate_affine ? 14 : 12; }
  bool StartLevel(int lvl) {
    lvl_ = lvl;
    if (relative_) target_ = tracker_.MotionTarget(T_f_kf_, anchor_);
    RsSE3Tracker::RowTimes cold;
    if (warm()) {
      const size_t n = PadToLanes(reference_.level(lvl).num_points);
      tau_.resize(n);
      tau_new_.resize(n);
      cold.to = tau_.data();
    }
    ne_ =
        tracker_.Evaluate(reference_.level(lvl), frame_.level(lvl), rows_, T_f_kf_, nu_, ab_, cold);
    return !TooFew(ne_);
  }
  template <class M, class V>
  void System(M* A, V* b) const {
    *A = ne_.H.topLeftCorner(Dim(), Dim());
    *b = -ne_.g.head(Dim());
    const RsSE3Tracker::PriorTerms prior = Prior(T_f_kf_, nu_);
    A->template topLeftCorner<12, 12>() += prior.H;
    b->template head<12>() -= prior.g;
    if (relative_) {  // ν = ν_tgt(δ) + Δ: A ← Mᵀ A M, b ← Mᵀ b, M = [I, 0; ∂ν_tgt/∂δ, I]
      const Mat6& D = target_.d_nu_d_delta;
      // Columns first (A M: the pose columns take the velocity's through D), then rows.
      A->leftCols(6) += A->middleCols(6, 6) * D;
      A->topRows(6) += D.transpose() * A->middleRows(6, 6);
      b->template head<6>() += D.transpose() * b->template segment<6>(6);
    }
  }
  // Acceptance compares the data cost plus the prior.
  double CostSum() const { return ne_.cost_sum + Prior(T_f_kf_, nu_).cost; }
  double DataCost() const { return ne_.cost_sum / ne_.num_residuals; }
  const RsSE3Tracker::NormalEquations& current() const { return ne_; }
  template <class V>
  double TryStep(const V& delta) {
    T_new_ = SE3::Exp(delta.template head<6>()) * T_f_kf_;
    nu_new_ = nu_;
    if (relative_) {  // the deviation from the target is kept, and stepped by Δ
      target_new_ = tracker_.MotionTarget(T_new_, anchor_);
      nu_new_ += target_new_.nu - target_.nu;
    }
    nu_new_ += delta.template segment<6>(6);
    ab_new_ = ab_;
    if (tracker_.options().base.estimate_affine) {
      ab_new_.a += delta(Dim() - 2);
      ab_new_.b += delta(Dim() - 1);
    }
    RsSE3Tracker::RowTimes warm_start;
    if (warm()) warm_start = {tau_.data(), tau_new_.data()};
    ne_new_ = tracker_.Evaluate(reference_.level(lvl_), frame_.level(lvl_), rows_, T_new_, nu_new_,
                                ab_new_, warm_start);
    return TooFew(ne_new_)
               ? INFINITY
               : (ne_new_.cost_sum + Prior(T_new_, nu_new_).cost) / ne_new_.num_residuals;
  }
  void AcceptStep() {
    T_f_kf_ = T_new_;
    nu_ = nu_new_;
    target_ = target_new_;
    ab_ = ab_new_;
    ne_ = std::move(ne_new_);
    tau_.swap(tau_new_);
  }
  // A velocity step moves the row poses by at most τ_max δν (τ_max: the largest |row time| in
  // the frame), so it counts with that weight against the pose step's size: near convergence
  // the rejected steps are mostly velocity, and |δν|² in (rad/s)² would keep the damping loop
  // evaluating steps that move no row pose measurably. t_r = 0: ν does not count at all.
  // Relative to the target the velocity's change is ∂ν_tgt/∂δ δ + Δ to first order.
  template <class V>
  double StepSizeSq(const V& delta) const {
    Vec6 d_nu = delta.template segment<6>(6);
    if (relative_) d_nu += target_.d_nu_d_delta * delta.template head<6>();
    return delta.template head<6>().squaredNorm() + tau_max_ * tau_max_ * d_nu.squaredNorm() +
           delta.tail(Dim() - 12).squaredNorm();  // affine a, b
  }

  const SE3& T_f_kf() const { return T_f_kf_; }
  const Vec6& velocity() const { return nu_; }
  const AffineBrightness& affine() const { return ab_; }

 private:
  // Steps start from the accepted estimate's rows (RsSE3TrackerParams::warm_row_iterations).
  bool warm() const { return tracker_.options().rs.warm_row_iterations > 0; }
  RsSE3Tracker::PriorTerms Prior(const SE3& T_f_kf, const Vec6& nu) const {
    return tracker_.Priors(T_f_kf, nu, nu_prior_, anchor_);
  }
  bool TooFew(const RsSE3Tracker::NormalEquations& ne) const {
    return TooFewResiduals(tracker_.options().base, frame_.level(lvl_), ne.num_residuals,
                           ne.cost_sum);
  }

  const RsSE3Tracker& tracker_;
  const TrackingReference& reference_;
  const TrackingFrame& frame_;
  const RowTimeModel rows_;
  int lvl_ = 0;
  bool relative_ = false;  // an anchor and the motion prior: ν relative to its target
  AnchoredVelocity target_, target_new_;  // ν_tgt at the accepted estimate, at the candidate
  double tau_max_ = 0;                    // s
  SE3 T_f_kf_, T_new_;
  Vec6 nu_, nu_new_, nu_prior_;
  AffineBrightness ab_, ab_new_;
  RsMotionAnchor anchor_;
  RsSE3Tracker::NormalEquations ne_, ne_new_;
  AlignedFloats tau_, tau_new_;  // row times of the level's points: accepted, candidate
};

}  // namespace

RsTrackingResult RsSE3Tracker::Track(const TrackingReference& reference, const TrackingFrame& frame,
                                     const RollingShutterTiming& timing, const SE3& T_kf_f_guess,
                                     const Vec6& velocity_guess, const Vec6& velocity_prior,
                                     const AffineBrightness& affine_guess,
                                     const RsMotionAnchor& anchor) {
  const SE3Tracker::Options& o = options_.base;
  CheckTrackingInputs(o, reference, frame, "RS tracker");
  if (!timing.Problem().empty()) throw InputError("", 0, "RS tracker: " + timing.Problem());
  const RowTimeModel rows = RowTimeModel::From(timing, reference.camera());

  RsTrackingResult out;
  SE3TrackingResult& result = out.tracking;
  RsProblem problem(*this, reference, frame, rows, T_kf_f_guess.Inverse(), velocity_guess,
                    velocity_prior, affine_guess, anchor);
  const bool ok = RunLevenbergMarquardt(o, &problem, &result.levels);
  const SE3& T_f_kf = problem.T_f_kf();
  const Vec6& nu = problem.velocity();
  result.affine = problem.affine();
  if (!ok || !Finite(T_f_kf) || !nu.allFinite()) {
    result.T_kf_f = Finite(T_f_kf) ? T_f_kf.Inverse() : T_kf_f_guess;
    out.velocity = nu.allFinite() ? nu : velocity_guess;
    result.lost = true;
    result.loss = TrackingLoss::kDiverged;
    result.final_cost = std::numeric_limits<double>::infinity();
    return out;
  }
  result.T_kf_f = T_f_kf.Inverse();
  out.velocity = nu;
  FinishTrackingResult(o, reference, frame, problem.current(), &result);
  return out;
}

}  // namespace rsslam
