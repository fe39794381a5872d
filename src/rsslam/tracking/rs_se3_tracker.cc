#include "rsslam/tracking/rs_se3_tracker.h"

#include <Eigen/Cholesky>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "rsslam/util/error.h"
#include "rsslam/util/timer.h"

namespace rsslam {

void RsSE3Tracker::Options::Check() const {
  base.Check();
  if (!(velocity_prior_weight_v >= 0) || !(velocity_prior_weight_w >= 0)) {
    throw InputError("", 0, "RS tracker: velocity prior weights must be >= 0");
  }
  if (row_iterations < 1 || row_iterations > 20) {
    throw InputError("", 0, "RS tracker: row_iterations must be in [1, 20]");
  }
}

RsSE3Tracker::RsSE3Tracker() : RsSE3Tracker(Options()) {}
RsSE3Tracker::RsSE3Tracker(const Options& options) : options_(options) { options_.Check(); }

void RsSE3Tracker::SetMaxFinalCost(double max_final_cost) {
  if (!(max_final_cost > 0)) throw InputError("", 0, "max_final_cost must be > 0");
  options_.base.max_final_cost = max_final_cost;
}

namespace {

using V8 = Eigen::Array<float, kTrackingLanes, 1>;
using V8i = Eigen::Array<int, kTrackingLanes, 1>;
using MapV8 = Eigen::Map<const V8>;

inline V8 C8(float c) { return V8::Constant(c); }

// Branch-free lane masks as in se3_tracker.cc (SSE2 compares and bitwise blends; Eigen 3.4's
// select() on a comparison runs lane by lane with branches).
inline V8 Less01(const V8& a, const V8& b) {  // a < b (false for NaN)
#if defined(__SSE2__)
  V8 out;
  const __m128 one = _mm_set1_ps(1.0f);
  for (int h = 0; h < kTrackingLanes; h += 4) {
    _mm_storeu_ps(
        out.data() + h,
        _mm_and_ps(_mm_cmplt_ps(_mm_loadu_ps(a.data() + h), _mm_loadu_ps(b.data() + h)), one));
  }
  return out;
#else
  return (a < b).select(V8::Ones(), V8::Zero());
#endif
}

// m ? x : y lane-wise for a 0/1 mask m; bitwise, so a NaN in the lane not taken never leaks.
inline V8 Pick(const V8& m, const V8& x, const V8& y) {
#if defined(__SSE2__)
  V8 out;
  const __m128 half = _mm_set1_ps(0.5f);
  for (int h = 0; h < kTrackingLanes; h += 4) {
    const __m128 mask = _mm_cmpgt_ps(_mm_loadu_ps(m.data() + h), half);
    _mm_storeu_ps(out.data() + h, _mm_or_ps(_mm_and_ps(mask, _mm_loadu_ps(x.data() + h)),
                                            _mm_andnot_ps(mask, _mm_loadu_ps(y.data() + h))));
  }
  return out;
#else
  return (m > 0.5f).select(x, y);
#endif
}

// Three lanes of vectors.
struct V3 {
  V8 x, y, z;
};
inline V3 Cross(const float w[3], const V3& a) {  // w × a, w constant
  return {w[1] * a.z - w[2] * a.y, w[2] * a.x - w[0] * a.z, w[0] * a.y - w[1] * a.x};
}
inline V3 Cross(const V3& a, const V3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// a + s b + t c
inline V3 Combine(const V3& a, const V8& s, const V3& b, const V8& t, const V3& c) {
  return {a.x + s * b.x + t * c.x, a.y + s * b.y + t * c.y, a.z + s * b.z + t * c.z};
}

// The row rotation Exp(−τω) and the left Jacobian J_l(−τω) by Rodrigues' formula with W = [ω]×
// (constant per evaluation) and θ = τ|ω|:
//   Exp(−τω) = I − τ s1 W + τ² s2 W²,   J_l(−τω) = I − τ s2 W + τ² s3 W²,
//   s1 = sin θ / θ,  s2 = (1 − cos θ) / θ²,  s3 = (θ − sin θ) / θ³,
// so a rotated vector costs two cross products with ω and no sin/cos per point. For θ ≤ 1 (τ|ω|:
// 1270°/s over the 45 ms the rows span at t_r = 30 ms) the Taylor series to θ⁸ are exact to float
// precision (the first omitted terms are θ¹⁰/11!, /12!, /13! < 3e-8); beyond it (a diverging
// step) the lanes use sin/cos.
constexpr float kSeriesMaxThetaSq = 1.0f;

struct RowCoefficients {
  V8 s1, s2, s3;
};

inline RowCoefficients RowCoefficientsAt(const V8& theta_sq, bool series) {
  RowCoefficients c;
  if (series) {
    const V8& x = theta_sq;
    c.s1 = 1.0f + x * (-1.0f / 6 + x * (1.0f / 120 + x * (-1.0f / 5040 + x * (1.0f / 362880))));
    c.s2 = 0.5f + x * (-1.0f / 24 + x * (1.0f / 720 + x * (-1.0f / 40320 + x * (1.0f / 3628800))));
    c.s3 = 1.0f / 6 +
           x * (-1.0f / 120 + x * (1.0f / 5040 + x * (-1.0f / 362880 + x * (1.0f / 39916800))));
    return c;
  }
  for (int k = 0; k < kTrackingLanes; ++k) {
    const double x = theta_sq[k];
    if (!(x > 1e-6)) {  // also non-finite input: any finite value, the lane is not used then
      c.s1[k] = static_cast<float>(1.0 - x / 6);
      c.s2[k] = static_cast<float>(0.5 - x / 24);
      c.s3[k] = static_cast<float>(1.0 / 6 - x / 120);
      continue;
    }
    const double th = std::sqrt(x);
    c.s1[k] = static_cast<float>(std::sin(th) / th);
    c.s2[k] = static_cast<float>((1.0 - std::cos(th)) / x);
    c.s3[k] = static_cast<float>((th - std::sin(th)) / (x * th));
  }
  return c;
}

// Everything one evaluation of a level reads, in float.
struct RsKernelInputs {
  const float *x, *y, *z, *var, *intensity;  // reference SoA (z = 1/D), padded to lanes
  int n;
  const float* igg;  // frame (I, gx, gy, 0) per pixel
  int width;
  float R[3][3], t[3];           // T_f_kf
  float v[3], w[3];              // velocity ν = (v, ω)
  float w_x_v[3], w_x_w_x_v[3];  // ω × v, ω × (ω × v)
  float w_sq;                    // |ω|²
  float ra, rb;                  // τ = ra + rb y_n
  float tau_lo, tau_hi;          // τ is clamped to the rows from −½ to 1½ image heights
  bool series;                   // τ|ω| ≤ 1 over that range (RowCoefficientsAt)
  int iterations;                // fixed-point steps on the row
  float fx, fy, cx, cy, u_max, v_max;
  float a, b;  // affine brightness
  float two_sigma_i_sq, var_weight, huber_k, diff_c, diff_g;
};

template <int N>
struct RsKernelSums {
  static constexpr int kNumH = N * (N + 1) / 2;
  double h[kNumH] = {}, g[N] = {};  // Σ w J'J'ᵀ, Σ w J' r with J' = −∂r/∂θ
  double cost = 0, r2 = 0, i = 0, i2 = 0;
  int num = 0, good = 0;
};

// One fused pass over a level's reference points in chunks that stay in L1, as SE3Tracker's
// kernel (se3_tracker.cc):
//  A (vectorised) warp into the first-row camera, the row by fixed point (rs_projection.h),
//    projection, bilinear cell and weights;
//  B (scalar gathers) sample (I, gx, gy) of the frame, prefetching ahead;
//  C (vectorised) residual, weight (eq. 2.16 + Huber), the implicit row Jacobian
//    (rs_projection.h) and the upper triangle of the normal equations, in float per chunk and
//    added into double per chunk.
// Points outside the frame, behind the camera, or with a non-finite sample get weight 0 through
// `valid`, their values replaced by zeros before any arithmetic.
template <int N>
__attribute__((noinline)) void RunRsKernel(const RsKernelInputs& in, RsKernelSums<N>* out) {
  constexpr int kNumH = RsKernelSums<N>::kNumH;
  constexpr int kChunk = 256;
  constexpr int kPrefetchAhead = 32;
  static_assert(kChunk % kTrackingLanes == 0, "chunks hold whole lane blocks");
  alignas(32) int off[kChunk];
  alignas(32) float wx[kChunk], wy[kChunk], s_i[kChunk], s_gx[kChunk], s_gy[kChunk];
  alignas(32) float c_in[kChunk], c_tau[kChunk], c_xn[kChunk], c_yn[kChunk], c_iz[kChunk];
  alignas(32) float c_q[3][kChunk], c_q0[3][kChunk];
  const size_t row4 = 4 * static_cast<size_t>(in.width);
  const V8 lane = V8::LinSpaced(kTrackingLanes, 0.0f, kTrackingLanes - 1.0f);
  const float n_f = static_cast<float>(in.n), width_f = static_cast<float>(in.width);
  const float k = in.huber_k;
  const V8 inf = C8(std::numeric_limits<float>::infinity());
  const V3 vel{C8(in.v[0]), C8(in.v[1]), C8(in.v[2])};
  const V3 w_x_v{C8(in.w_x_v[0]), C8(in.w_x_v[1]), C8(in.w_x_v[2])};
  const V3 w_x_w_x_v{C8(in.w_x_w_x_v[0]), C8(in.w_x_w_x_v[1]), C8(in.w_x_w_x_v[2])};
  const V3 trans{C8(in.t[0]), C8(in.t[1]), C8(in.t[2])};

  for (int c0 = 0; c0 < in.n; c0 += kChunk) {
    const int cn = PadToLanes(std::min(kChunk, in.n - c0));

    // A: q₀ = T_f_kf p; q(τ) = Exp(−τω)(q₀ − τ v) at the row of the previous step's y_n.
    for (int i = 0; i < cn; i += kTrackingLanes) {
      const int gi = c0 + i;
      const V8 x = MapV8(in.x + gi), y = MapV8(in.y + gi), z = MapV8(in.z + gi);
      const V3 q0{in.R[0][0] * x + in.R[0][1] * y + in.R[0][2] * z + in.t[0],
                  in.R[1][0] * x + in.R[1][1] * y + in.R[1][2] * z + in.t[1],
                  in.R[2][0] * x + in.R[2][1] * y + in.R[2][2] * z + in.t[2]};
      V8 alive = Less01(C8(1e-6f), q0.z) * Less01(lane + static_cast<float>(gi), C8(n_f));
      V8 yn = q0.y / q0.z.max(1e-6f);
      V8 tau = V8::Zero();
      V3 q = q0;
      for (int it = 0; it < in.iterations; ++it) {
        tau = (in.ra + in.rb * yn).max(in.tau_lo).min(in.tau_hi);
        const RowCoefficients rc = RowCoefficientsAt(tau.square() * in.w_sq, in.series);
        const V3 u{q0.x - tau * vel.x, q0.y - tau * vel.y, q0.z - tau * vel.z};
        const V3 wu = Cross(in.w, u);
        q = Combine(u, -tau * rc.s1, wu, tau.square() * rc.s2, Cross(in.w, wu));
        alive *= Less01(C8(1e-6f), q.z);
        yn = q.y / q.z.max(1e-6f);
      }
      const V8 iz = q.z.max(1e-6f).inverse();
      const V8 xn = q.x * iz;
      yn = q.y * iz;
      const V8 u = in.fx * xn + in.cx, v = in.fy * yn + in.cy;
      const V8 ins = alive * Less01(C8(1.0f), u) * Less01(C8(1.0f), v) * Less01(u, C8(in.u_max)) *
                     Less01(v, C8(in.v_max));
      // NaN-safe: lanes outside convert a constant, never a wild value.
      const V8 uc = Pick(ins, u, C8(1.5f)), vc = Pick(ins, v, C8(1.5f));
      const V8 ixf = uc.cast<int>().cast<float>(), iyf = vc.cast<int>().cast<float>();
      Eigen::Map<V8>(wx + i) = uc - ixf;
      Eigen::Map<V8>(wy + i) = vc - iyf;
      Eigen::Map<V8i>(off + i) = (iyf * width_f + ixf).cast<int>();
      Eigen::Map<V8>(c_in + i) = ins;
      Eigen::Map<V8>(c_tau + i) = Pick(ins, tau, V8::Zero());
      Eigen::Map<V8>(c_xn + i) = Pick(ins, xn, V8::Zero());
      Eigen::Map<V8>(c_yn + i) = Pick(ins, yn, V8::Zero());
      Eigen::Map<V8>(c_iz + i) = Pick(ins, iz, V8::Zero());
      Eigen::Map<V8>(c_q[0] + i) = Pick(ins, q.x, V8::Zero());
      Eigen::Map<V8>(c_q[1] + i) = Pick(ins, q.y, V8::Zero());
      Eigen::Map<V8>(c_q[2] + i) = Pick(ins, q.z, V8::Zero());
      Eigen::Map<V8>(c_q0[0] + i) = Pick(ins, q0.x, V8::Zero());
      Eigen::Map<V8>(c_q0[1] + i) = Pick(ins, q0.y, V8::Zero());
      Eigen::Map<V8>(c_q0[2] + i) = Pick(ins, q0.z, V8::Zero());
    }

    // B: bilinear (I, gx, gy) at the projected points.
    for (int i = 0; i < cn; ++i) {
      if (i + kPrefetchAhead < cn) {
        const float* pf = in.igg + 4 * static_cast<size_t>(off[i + kPrefetchAhead]);
        __builtin_prefetch(pf);
        __builtin_prefetch(pf + row4);
      }
      using A4 = Eigen::Array4f;
      using MapA4 = Eigen::Map<const A4>;
      const float* p0 = in.igg + 4 * static_cast<size_t>(off[i]);
      const float* p1 = p0 + row4;
      const float fx = wx[i], fy = wy[i];
      const A4 sv = (1.0f - fy) * ((1.0f - fx) * MapA4(p0) + fx * MapA4(p0 + 4)) +
                    fy * ((1.0f - fx) * MapA4(p1) + fx * MapA4(p1 + 4));
      s_i[i] = sv[0];
      s_gx[i] = sv[1];
      s_gy[i] = sv[2];
    }

    // C: residuals, weights, Jacobians, normal equations.
    V8 h[kNumH], gg[N];
    for (V8& e : h) e.setZero();
    for (V8& e : gg) e.setZero();
    V8 cost = V8::Zero(), r2 = V8::Zero(), isum = V8::Zero(), i2sum = V8::Zero();
    V8 num = V8::Zero(), good = V8::Zero();
    for (int i = 0; i < cn; i += kTrackingLanes) {
      const int gi = c0 + i;
      const V8 s = MapV8(s_i + i), su = MapV8(s_gx + i), sv = MapV8(s_gy + i);
      // Invalid pixels (non-finite samples) are dropped like points outside the image.
      const V8 valid = MapV8(c_in + i) * Less01((s + su + sv).abs(), inf);
      const V8 ikf = MapV8(in.intensity + gi);
      const V8 r = Pick(valid, in.a * ikf + in.b - s, V8::Zero());  // eq. 2.17
      const V8 gu = Pick(valid, su, V8::Zero()), gv = Pick(valid, sv, V8::Zero());
      const V8 gx = in.fx * gu, gy = in.fy * gv;
      good += valid * Less01(r.square(), in.diff_c + in.diff_g * (gu.square() + gv.square()));
      num += valid;
      r2 += r.square();
      isum += valid * ikf;
      i2sum += valid * ikf.square();

      const V8 tau = MapV8(c_tau + i);
      const V8 xn = MapV8(c_xn + i), yn = MapV8(c_yn + i), iz = MapV8(c_iz + i);
      const V3 q{MapV8(c_q[0] + i), MapV8(c_q[1] + i), MapV8(c_q[2] + i)};
      const V3 q0{MapV8(c_q0[0] + i), MapV8(c_q0[1] + i), MapV8(c_q0[2] + i)};
      const RowCoefficients rc = RowCoefficientsAt(tau.square() * in.w_sq, in.series);
      // Exp(−τω) x = x − a1 ω×x + a2 ω×(ω×x); its transpose flips the sign of a1.
      const V8 a1 = tau * rc.s1, a2 = tau.square() * rc.s2;
      // ∂q/∂τ = −ω × q − Exp(−τω) v, and its image motion ∂(x_n, y_n)/∂τ.
      const V3 Rv = Combine(vel, -a1, w_x_v, a2, w_x_w_x_v);
      const V3 wq = Cross(in.w, q);
      const V8 dqx = -wq.x - Rv.x, dqy = -wq.y - Rv.y, dqz = -wq.z - Rv.z;
      const V8 dx_dtau = iz * (dqx - xn * dqz), dy_dtau = iz * (dqy - yn * dqz);
      const V8 inv_denom = (1.0f - in.rb * dy_dtau).inverse();
      // J' = G_x dx + G_y dy with dy = ∂y/∂θ / denom, dx = ∂x/∂θ + ∂x/∂τ b dy: the weight of
      // ∂y/∂θ, then (G ∂n/∂q) at fixed τ as B_q and through the rotation as B.
      const V8 cyw = (gy + gx * dx_dtau * in.rb) * inv_denom;
      const V3 Bq{gx * iz, cyw * iz, -(gx * xn + cyw * yn) * iz};
      const V3 wB = Cross(in.w, Bq);
      const V3 B = Combine(Bq, a1, wB, a2, Cross(in.w, wB));  // Exp(−τω)ᵀ B_q
      const V3 rot = Cross(q0, B);                            // −B [q₀]×
      const V3 e = Cross(Bq, q);
      const V3 we = Cross(in.w, e);
      const V3 jl = Combine(e, tau * rc.s2, we, tau.square() * rc.s3, Cross(in.w, we));
      // ∂r/∂D (eq. 2.16's weight) with the row camera's translation Exp(−τω)(t − τ v), the row
      // dependence neglected; 1/D is the reference point's z.
      const V3 ut{trans.x - tau * vel.x, trans.y - tau * vel.y, trans.z - tau * vel.z};
      const V3 wut = Cross(in.w, ut);
      const V3 te = Combine(ut, -a1, wut, a2, Cross(in.w, wut));
      const V8 drdd = (gx * (te.x - te.z * xn) + gy * (te.y - te.z * yn)) * iz * MapV8(in.z + gi);
      const V8 inv_var =
          (in.two_sigma_i_sq + in.var_weight * MapV8(in.var + gi) * drdd.square()).inverse();
      const V8 en = r.abs() * inv_var.sqrt();  // eq. 2.15
      // Huber without branches: weight min(1, k/e) = k / max(e, k), cost ½ min(e, k)² +
      // k (e − min(e, k)).
      const V8 ek = en.min(k);
      const V8 w = (k / en.max(k)) * inv_var * valid;
      cost += valid * (0.5f * ek.square() + k * (en - ek));
      V8 j[N];
      j[0] = B.x;
      j[1] = B.y;
      j[2] = B.z;
      j[3] = rot.x;
      j[4] = rot.y;
      j[5] = rot.z;
      j[6] = -tau * B.x;
      j[7] = -tau * B.y;
      j[8] = -tau * B.z;
      j[9] = tau * jl.x;  // τ J_l(−τω)ᵀ (B_q × q)
      j[10] = tau * jl.y;
      j[11] = tau * jl.z;
      if constexpr (N == 14) {
        j[12] = -ikf;
        j[13] = -V8::Ones();
      }
      const V8 wr = w * r;
      int m = 0;
      for (int p = 0; p < N; ++p) {
        const V8 wj = w * j[p];
        gg[p] += j[p] * wr;
        for (int qq = p; qq < N; ++qq) h[m++] += wj * j[qq];
      }
    }
    for (int m = 0; m < kNumH; ++m) out->h[m] += h[m].sum();
    for (int p = 0; p < N; ++p) out->g[p] += gg[p].sum();
    out->cost += cost.sum();
    out->r2 += r2.sum();
    out->i += isum.sum();
    out->i2 += i2sum.sum();
    out->num += static_cast<int>(num.sum());
    out->good += static_cast<int>(good.sum());
  }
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

}  // namespace

RsSE3Tracker::NormalEquations RsSE3Tracker::Evaluate(const TrackingReferenceLevel& ref,
                                                     const TrackingFrameLevel& frame,
                                                     const RowTimeModel& rows, const SE3& T_f_kf,
                                                     const Vec6& velocity,
                                                     const AffineBrightness& affine) const {
  RSSLAM_CHECK(!frame.empty());
  const SE3Tracker::Options& o = options_.base;
  RsKernelInputs in;
  in.x = ref.x.data();
  in.y = ref.y.data();
  in.z = ref.z.data();
  in.var = ref.idepth_var.data();
  in.intensity = ref.intensity.data();
  in.n = ref.num_points;
  in.igg = frame.igg.data();
  in.width = frame.width;
  const Mat3 R = T_f_kf.rotationMatrix();
  const Vec3 t = T_f_kf.translation();
  const Vec3 v = velocity.head<3>(), w = velocity.tail<3>();
  const Vec3 w_x_v = w.cross(v), w_x_w_x_v = w.cross(w_x_v);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) in.R[r][c] = static_cast<float>(R(r, c));
    in.t[r] = static_cast<float>(t(r));
    in.v[r] = static_cast<float>(v(r));
    in.w[r] = static_cast<float>(w(r));
    in.w_x_v[r] = static_cast<float>(w_x_v(r));
    in.w_x_w_x_v[r] = static_cast<float>(w_x_w_x_v(r));
  }
  in.w_sq = static_cast<float>(w.squaredNorm());
  in.ra = static_cast<float>(rows.a);
  in.rb = static_cast<float>(rows.b);
  // τ over the rows from half an image above to half an image below the frame: points that
  // iterate further are outside the image anyway.
  const double yn_a = (-0.5 * frame.height - frame.camera.cy) / frame.camera.fy;
  const double yn_b = (1.5 * frame.height - frame.camera.cy) / frame.camera.fy;
  const double tau_a = rows.Tau(yn_a), tau_b = rows.Tau(yn_b);
  in.tau_lo = static_cast<float>(std::min(tau_a, tau_b));
  in.tau_hi = static_cast<float>(std::max(tau_a, tau_b));
  const double tau_abs = std::max(std::abs(tau_a), std::abs(tau_b));
  in.series = tau_abs * tau_abs * w.squaredNorm() <= kSeriesMaxThetaSq;
  in.iterations = options_.row_iterations;
  in.fx = static_cast<float>(frame.camera.fx);
  in.fy = static_cast<float>(frame.camera.fy);
  in.cx = static_cast<float>(frame.camera.cx);
  in.cy = static_cast<float>(frame.camera.cy);
  in.u_max = frame.width - 2.0f;
  in.v_max = frame.height - 2.0f;
  in.a = static_cast<float>(affine.a);
  in.b = static_cast<float>(affine.b);
  in.two_sigma_i_sq = static_cast<float>(o.two_sigma_i_sq);
  in.var_weight = static_cast<float>(o.var_weight);
  in.huber_k = static_cast<float>(o.huber_k);
  in.diff_c = static_cast<float>(o.max_diff_constant);
  in.diff_g = static_cast<float>(o.max_diff_grad_mult);

  NormalEquations ne;
  double r2 = 0, i_sum = 0, i2_sum = 0;
  if (o.estimate_affine) {
    RsKernelSums<14> s;
    RunRsKernel<14>(in, &s);
    ToNormalEquations(s, &ne);
    r2 = s.r2, i_sum = s.i, i2_sum = s.i2;
  } else {
    RsKernelSums<12> s;
    RunRsKernel<12>(in, &s);
    ToNormalEquations(s, &ne);
    r2 = s.r2, i_sum = s.i, i2_sum = s.i2;
  }
  ne.dim = o.estimate_affine ? 14 : 12;
  const int m = ne.num_residuals;
  if (m > 1) {
    const double mean_i = i_sum / m;
    const double contrast_var = std::max(0.0, i2_sum / m - mean_i * mean_i) * affine.a * affine.a;
    ne.residual_to_contrast = contrast_var > 0 ? (r2 / m) / (2.0 * contrast_var)
                                               : std::numeric_limits<double>::infinity();
  }
  return ne;
}

RsTrackingResult RsSE3Tracker::Track(const TrackingReference& reference, const TrackingFrame& frame,
                                     const RollingShutterTiming& timing, const SE3& T_kf_f_guess,
                                     const Vec6& velocity_guess, const Vec6& velocity_prior,
                                     const AffineBrightness& affine_guess) {
  const SE3Tracker::Options& o = options_.base;
  if (reference.num_levels() <= o.coarsest_level || frame.num_levels() <= o.coarsest_level) {
    throw InputError("", 0, "RS tracker: the pyramids have fewer levels than coarsest_level + 1");
  }
  if (frame.level(0).width != reference.camera().width ||
      frame.level(0).height != reference.camera().height) {
    throw InputError("", 0, "RS tracker: frame and keyframe differ in size");
  }
  for (int l = o.finest_level; l <= o.coarsest_level; ++l) {
    if (frame.level(l).empty()) {
      throw InputError("", 0, "RS tracker: frame pyramid lacks level " + std::to_string(l));
    }
  }
  if (!timing.Problem().empty()) throw InputError("", 0, "RS tracker: " + timing.Problem());
  const RowTimeModel rows = RowTimeModel::From(timing, reference.camera());

  RsTrackingResult out;
  SE3TrackingResult& result = out.tracking;
  SE3 T_f_kf = T_kf_f_guess.Inverse();
  Vec6 nu = velocity_guess;
  AffineBrightness ab = affine_guess;
  const int dim = o.estimate_affine ? 14 : 12;
  Vec6 prior_w;
  prior_w << Eigen::Vector3d::Constant(options_.velocity_prior_weight_v),
      Eigen::Vector3d::Constant(options_.velocity_prior_weight_w);
  auto prior_cost = [&](const Vec6& x) {
    return 0.5 * (prior_w.array() * (x - velocity_prior).array().square()).sum();
  };
  auto finish_lost = [&](TrackingLoss why) {
    result.T_kf_f = Finite(T_f_kf) ? T_f_kf.Inverse() : T_kf_f_guess;
    out.velocity = nu.allFinite() ? nu : velocity_guess;
    result.affine = ab;
    result.lost = true;
    result.loss = why;
    result.final_cost = std::numeric_limits<double>::infinity();
    return out;
  };
  auto too_few = [&](const NormalEquations& ne, int lvl) {
    const TrackingFrameLevel& fl = frame.level(lvl);
    const double need =
        std::max<double>(o.min_in_image_absolute, o.min_in_image_per_pixel * fl.width * fl.height);
    return ne.num_residuals < need || !std::isfinite(ne.cost_sum);
  };

  NormalEquations ne;
  for (int lvl = o.coarsest_level; lvl >= o.finest_level; --lvl) {
    const TrackingReferenceLevel& rl = reference.level(lvl);
    const TrackingFrameLevel& fl = frame.level(lvl);
    const Stopwatch level_time;
    const double level_cpu0 = ThreadCpuSeconds();
    SE3TrackingLevelStats st;
    st.level = lvl;
    ne = Evaluate(rl, fl, rows, T_f_kf, nu, ab);
    ++st.evaluations;
    if (too_few(ne, lvl)) {
      result.levels.push_back(st);
      return finish_lost(TrackingLoss::kDiverged);
    }
    // Acceptance compares the data cost plus the prior, per residual.
    double last_cost = (ne.cost_sum + prior_cost(nu)) / ne.num_residuals;
    st.initial_cost = ne.cost_sum / ne.num_residuals;
    double lambda = o.lambda_initial;
    bool converged = false;
    for (int it = 0; it < o.max_iterations[lvl] && !converged; ++it) {
      for (int tries = 1;; ++tries) {
        // Dynamic size bounded by 14: no heap allocation per step.
        using MatX14 = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 14, 14>;
        using VecX14 = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 14, 1>;
        MatX14 A0 = ne.H.topLeftCorner(dim, dim);
        VecX14 b = -ne.g.head(dim);
        for (int k = 0; k < 6; ++k) {
          A0(6 + k, 6 + k) += prior_w(k);
          b(6 + k) -= prior_w(k) * (nu(k) - velocity_prior(k));
        }
        MatX14 A = A0;
        const double tiny = 1e-12 * std::max(A.diagonal().maxCoeff(), 1e-30);
        for (int d = 0; d < dim; ++d) A(d, d) = A(d, d) * (1.0 + lambda) + tiny;
        const VecX14 delta = A.ldlt().solve(b);
        if (!delta.allFinite()) {
          ++st.iterations;
          result.levels.push_back(st);
          return finish_lost(TrackingLoss::kDiverged);
        }
        // As SE3Tracker (Options::predicted_convergence): the Gauss–Newton model of data cost
        // plus prior predicts a decrease bᵀδ − ½ δᵀA₀δ; below the convergence test's margin
        // the step is not evaluated.
        if (o.predicted_convergence &&
            b.dot(delta) - 0.5 * delta.dot(A0 * delta) <=
                (1.0 - o.convergence_eps[lvl]) * last_cost * ne.num_residuals) {
          converged = true;
          break;
        }
        ++st.iterations;
        const SE3 T_new = SE3::Exp(delta.head<6>()) * T_f_kf;
        const Vec6 nu_new = nu + delta.segment<6>(6);
        AffineBrightness ab_new = ab;
        if (dim == 14) {
          ab_new.a += delta(12);
          ab_new.b += delta(13);
        }
        NormalEquations ne_new = Evaluate(rl, fl, rows, T_new, nu_new, ab_new);
        ++st.evaluations;
        const double cost_new = too_few(ne_new, lvl)
                                    ? INFINITY
                                    : (ne_new.cost_sum + prior_cost(nu_new)) / ne_new.num_residuals;
        if (cost_new < last_cost) {
          T_f_kf = T_new;
          nu = nu_new;
          ab = ab_new;
          ne = std::move(ne_new);
          converged = cost_new / last_cost > o.convergence_eps[lvl];
          last_cost = cost_new;
          lambda = lambda <= o.lambda_restart ? 0.0 : lambda * o.lambda_success_factor;
          break;
        }
        if (!(delta.squaredNorm() > o.step_size_min_sq) || tries >= 30) {
          converged = true;
          break;
        }
        lambda = lambda == 0.0 ? o.lambda_restart : lambda * std::pow(o.lambda_fail_factor, tries);
      }
    }
    st.final_cost = ne.cost_sum / ne.num_residuals;
    st.num_residuals = ne.num_residuals;
    st.good = ne.good;
    st.bad = ne.bad;
    st.time_s = level_time.ElapsedSeconds();
    st.cpu_time_s = ThreadCpuSeconds() - level_cpu0;
    result.levels.push_back(st);
  }

  if (!Finite(T_f_kf) || !nu.allFinite()) return finish_lost(TrackingLoss::kDiverged);
  const TrackingFrameLevel& fine = frame.level(o.finest_level);
  result.T_kf_f = T_f_kf.Inverse();
  out.velocity = nu;
  result.affine = ab;
  result.good = ne.good;
  result.bad = ne.bad;
  result.good_fraction = ne.num_residuals > 0 ? double(ne.good) / ne.num_residuals : 0.0;
  const int ref_points = reference.level(o.finest_level).num_points;
  result.point_usage = ref_points > 0 ? double(ne.num_residuals) / ref_points : 0.0;
  result.final_cost = result.levels.back().final_cost;
  result.residual_to_contrast = ne.residual_to_contrast;
  result.hessian = ne.H.topLeftCorner<6, 6>();
  ClassifyTrackingLoss(o, fine.width, fine.height, &result);
  return out;
}

}  // namespace rsslam
