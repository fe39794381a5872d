#include "rsslam/tracking/se3_tracker.h"

#include <Eigen/Cholesky>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
// The AVX2 kernel is compiled with a function target attribute and picked at run time, so the
// build needs no extra flags and the binary still runs on any x86-64.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define RSSLAM_TRACKING_AVX2 1
#include <immintrin.h>
#else
#define RSSLAM_TRACKING_AVX2 0
#endif
#include <algorithm>
#include <cmath>
#include <ctime>
#include <limits>
#include <string>

#include "rsslam/tracking/levenberg_marquardt.h"
#include "rsslam/tracking/point_kernel_inputs.h"
#include "rsslam/util/error.h"

namespace rsslam {

const char* ToString(TrackingLoss loss) {
  switch (loss) {
    case TrackingLoss::kNone:
      return "none";
    case TrackingLoss::kDiverged:
      return "diverged";
    case TrackingLoss::kTooFewGood:
      return "too few good residuals";
    case TrackingLoss::kLowGoodFraction:
      return "good fraction too small";
    case TrackingLoss::kHighCost:
      return "final cost too high";
    case TrackingLoss::kBadBrightness:
      return "brightness gain out of range";
    case TrackingLoss::kUnexplained:
      return "residual as large as the texture contrast";
  }
  return "?";
}

void SE3Tracker::Options::Check() const {
  CheckOptionRanges(*this);
  schedule.Check();
  if (!(max_affine_gain > min_affine_gain)) {
    throw InputError("", 0, "SE3 tracker: expected min_affine_gain < max_affine_gain");
  }
}

void ClassifyTrackingLoss(const SE3Tracker::Options& o, int finest_width, int finest_height,
                          SE3TrackingResult* result) {
  if (result->good < o.loss.min_good_per_pixel * finest_width * finest_height) {
    result->lost = true;
    result->loss = TrackingLoss::kTooFewGood;
  } else if (result->good_fraction < o.loss.min_good_fraction) {
    result->lost = true;
    result->loss = TrackingLoss::kLowGoodFraction;
  } else if (o.estimate_affine &&
             !(result->affine.a >= o.min_affine_gain && result->affine.a <= o.max_affine_gain)) {
    result->lost = true;
    result->loss = TrackingLoss::kBadBrightness;
  } else if (!(result->final_cost <= o.loss.max_final_cost)) {
    result->lost = true;
    result->loss = TrackingLoss::kHighCost;
  } else if (!(result->residual_to_contrast <= o.loss.max_residual_to_contrast)) {
    result->lost = true;
    result->loss = TrackingLoss::kUnexplained;
  } else {
    result->lost = false;
    result->loss = TrackingLoss::kNone;
  }
}

double ThreadCpuSeconds() {
  timespec ts{};
  if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0.0;
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

bool SE3Tracker::Avx2KernelAvailable() {
#if RSSLAM_TRACKING_AVX2
  static const bool available = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return available;
#else
  return false;
#endif
}

SE3Tracker::SE3Tracker() : SE3Tracker(Options()) {}
SE3Tracker::SE3Tracker(const Options& options) : options_(options) { options_.Check(); }

void SE3Tracker::SetMaxFinalCost(double max_final_cost) {
  if (!(max_final_cost > 0)) throw InputError("", 0, "max_final_cost must be > 0");
  options_.loss.max_final_cost = max_final_cost;
}

namespace {

using V8 = Eigen::Array<float, kTrackingLanes, 1>;
using V8i = Eigen::Array<int, kTrackingLanes, 1>;
using MapV8 = Eigen::Map<const V8>;

// Branch-free lane masks (1.0f / 0.0f). Eigen 3.4 evaluates select() on a comparison lane by
// lane with branches, several times slower than the arithmetic around it; these use SSE2
// compares and bitwise blends (the x86-64 baseline), with a plain Eigen fallback elsewhere.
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

inline V8 C8(float c) { return V8::Constant(c); }

// Everything one evaluation of a level reads, in float.
struct LevelKernelInputs : PointKernelInputs {
  float R[3][3], t[3];  // T_f_kf
  float a, b;           // affine brightness
};

// Double sums of one evaluation; H is the upper triangle, row-major.
template <int N>
struct LevelKernelSums {
  static constexpr int kNumH = N * (N + 1) / 2;
  double h[kNumH] = {}, g[N] = {};  // Σ w J'J'ᵀ, Σ w J' r with J' = −∂r/∂θ
  double cost = 0, r2 = 0, i = 0, i2 = 0;
  int num = 0, good = 0;
};

// One fused pass over a level's reference points, in chunks of kChunk points that stay in L1:
//  A (vectorised) warp and project 8 points at a time, bilinear corner offsets and weights;
//  B (scalar gathers, 4-float arithmetic) sample (I, gx, gy) of the frame, prefetching ahead
//    (the frame pyramid is larger than the caches);
//  C (vectorised) residual, variance-normalised Huber weight and the upper triangle of the
//    normal equations, accumulated in float per chunk and added into double per chunk (the
//    float error of ≤ 32 additions per lane stays far below the noise of the data).
// Points outside the frame, behind the camera, or whose sample is not finite (invalid pixels
// of a rectified image) get weight 0 through `valid`, never a branch: their values are
// replaced by zeros before any arithmetic so nothing non-finite reaches the sums.
// Over 80 lines on purpose: a SIMD kernel, its three phases fused in one chunk loop.
template <int N>
__attribute__((noinline)) void RunLevelKernel(const LevelKernelInputs& in,
                                              LevelKernelSums<N>* out) {
  constexpr int kNumH = LevelKernelSums<N>::kNumH;
  constexpr int kChunk = 256;
  constexpr int kPrefetchAhead = 32;
  static_assert(kChunk % kTrackingLanes == 0, "chunks hold whole lane blocks");
  alignas(32) int off[kChunk];
  alignas(32) float wx[kChunk], wy[kChunk], s_i[kChunk], s_gx[kChunk], s_gy[kChunk];
  alignas(32) float c_xn[kChunk], c_yn[kChunk], c_iz[kChunk], c_in[kChunk];
  const size_t row4 = 4 * static_cast<size_t>(in.width);
  const V8 lane = V8::LinSpaced(kTrackingLanes, 0.0f, kTrackingLanes - 1.0f);
  const float n_f = static_cast<float>(in.n), width_f = static_cast<float>(in.width);
  const float k = in.huber_k;
  const V8 inf = C8(std::numeric_limits<float>::infinity());

  for (int c0 = 0; c0 < in.n; c0 += kChunk) {
    const int cn = PadToLanes(std::min(kChunk, in.n - c0));

    // A: q = R p + t and its projection; the bilinear cell of points outside is pixel (1, 1)
    // (any readable cell: their weight is 0).
    for (int i = 0; i < cn; i += kTrackingLanes) {
      const int gi = c0 + i;
      const V8 x = MapV8(in.x + gi), y = MapV8(in.y + gi), z = MapV8(in.z + gi);
      const V8 qx = in.R[0][0] * x + in.R[0][1] * y + in.R[0][2] * z + in.t[0];
      const V8 qy = in.R[1][0] * x + in.R[1][1] * y + in.R[1][2] * z + in.t[1];
      const V8 qz = in.R[2][0] * x + in.R[2][1] * y + in.R[2][2] * z + in.t[2];
      const V8 iz = qz.max(1e-6f).inverse();
      const V8 xn = qx * iz, yn = qy * iz;
      const V8 u = in.fx * xn + in.cx, v = in.fy * yn + in.cy;
      // Inside the frame, in front of the camera, and a real point (not lane padding).
      const V8 ins = Less01(C8(1e-6f), qz) * Less01(C8(1.0f), u) * Less01(C8(1.0f), v) *
                     Less01(u, C8(in.u_max)) * Less01(v, C8(in.v_max)) *
                     Less01(lane + static_cast<float>(gi), C8(n_f));
      // NaN-safe: lanes outside convert a constant, never a wild value.
      const V8 uc = Pick(ins, u, C8(1.5f)), vc = Pick(ins, v, C8(1.5f));
      const V8 ixf = uc.cast<int>().cast<float>(), iyf = vc.cast<int>().cast<float>();
      Eigen::Map<V8>(wx + i) = uc - ixf;
      Eigen::Map<V8>(wy + i) = vc - iyf;
      // Exact in float: pixel indices are far below 2^24.
      Eigen::Map<V8i>(off + i) = (iyf * width_f + ixf).cast<int>();
      Eigen::Map<V8>(c_xn + i) = Pick(ins, xn, V8::Zero());
      Eigen::Map<V8>(c_yn + i) = Pick(ins, yn, V8::Zero());
      Eigen::Map<V8>(c_iz + i) = Pick(ins, iz, V8::Zero());
      Eigen::Map<V8>(c_in + i) = ins;
    }

    // B: bilinear (I, gx, gy) at the warped points.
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
      const A4 s = (1.0f - fy) * ((1.0f - fx) * MapA4(p0) + fx * MapA4(p0 + 4)) +
                   fy * ((1.0f - fx) * MapA4(p1) + fx * MapA4(p1 + 4));
      s_i[i] = s[0];
      s_gx[i] = s[1];
      s_gy[i] = s[2];
    }

    // C: residuals, weights, normal equations.
    V8 h[kNumH], gg[N];
    for (V8& e : h) e.setZero();
    for (V8& e : gg) e.setZero();
    V8 cost = V8::Zero(), r2 = V8::Zero(), isum = V8::Zero(), i2sum = V8::Zero();
    V8 num = V8::Zero(), good = V8::Zero();
    for (int i = 0; i < cn; i += kTrackingLanes) {
      const int gi = c0 + i;
      const V8 s = MapV8(s_i + i), su = MapV8(s_gx + i), sv = MapV8(s_gy + i);
      // A non-finite sample (or gradient) makes the sum non-finite: |NaN| < ∞ is false.
      const V8 valid = MapV8(c_in + i) * Less01((s + su + sv).abs(), inf);
      const V8 ikf = MapV8(in.intensity + gi);
      const V8 r = Pick(valid, in.a * ikf + in.b - s, V8::Zero());  // eq. 2.17
      const V8 gu = Pick(valid, su, V8::Zero()), gv = Pick(valid, sv, V8::Zero());
      const V8 gx = in.fx * gu, gy = in.fy * gv;  // G = (fx g_u, fy g_v)
      const V8 xn = MapV8(c_xn + i), yn = MapV8(c_yn + i), iz = MapV8(c_iz + i);
      // LSD-SLAM's "good" residual test.
      good += valid * Less01(r.square(), in.diff_c + in.diff_g * (gu.square() + gv.square()));
      num += valid;
      r2 += r.square();
      isum += valid * ikf;
      i2sum += valid * ikf.square();
      // ∂r/∂D (sign dropped, it is squared): G · ∂pixel/∂D, see DPixelDIdepth; 1/D is the
      // reference point's z.
      const V8 drdd =
          (gx * (in.t[0] - in.t[2] * xn) + gy * (in.t[1] - in.t[2] * yn)) * iz * MapV8(in.z + gi);
      const V8 inv_var = (in.two_sigma_i_sq + in.var_weight * MapV8(in.var + gi) * drdd.square())
                             .inverse();      // eq. 2.16
      const V8 e = r.abs() * inv_var.sqrt();  // normalised residual, eq. 2.15
      // Huber without branches: weight min(1, k/e) = k / max(e, k); cost ½ min(e,k)² + k (e −
      // min(e,k)).
      const V8 ek = e.min(k);
      const V8 w = (k / e.max(k)) * inv_var * valid;
      cost += valid * (0.5f * ek.square() + k * (e - ek));
      // J' = −∂r/∂θ: image derivative w.r.t. the pose (GradientTimesDPixelDPose), −I_kf, −1.
      V8 j[N];
      j[0] = iz * gx;
      j[1] = iz * gy;
      j[2] = -(gx * xn + gy * yn) * iz;
      j[3] = -gx * xn * yn - gy * (1.0f + yn.square());
      j[4] = gx * (1.0f + xn.square()) + gy * xn * yn;
      j[5] = gy * xn - gx * yn;
      if constexpr (N == 8) {
        j[6] = -ikf;
        j[7] = -V8::Ones();
      }
      const V8 wr = w * r;
      int m = 0;
      for (int p = 0; p < N; ++p) {
        const V8 wj = w * j[p];
        gg[p] += j[p] * wr;
        for (int q = p; q < N; ++q) h[m++] += wj * j[q];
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

#if RSSLAM_TRACKING_AVX2
// RunLevelKernel for CPUs with AVX2 and FMA, chosen at run time (the build keeps the x86-64
// baseline flags): the same three phases and sums, 8 lanes in one 256-bit register, fused
// multiply-adds, and phase B's samples transposed to lanes in registers instead of through
// scalar stores. Raw intrinsics rather than Eigen: Eigen picks its packet width when compiled,
// not per function. Float rounding differs from the baseline kernel (FMA), nothing else.
namespace avx2 {

#define RSSLAM_AVX2 __attribute__((target("avx2,fma")))

RSSLAM_AVX2 inline __m256 Set(float c) { return _mm256_set1_ps(c); }
RSSLAM_AVX2 inline __m256 Abs(__m256 a) { return _mm256_andnot_ps(_mm256_set1_ps(-0.0f), a); }
RSSLAM_AVX2 inline __m256 Lt(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
RSSLAM_AVX2 inline float Sum(__m256 a) {
  const __m128 s4 = _mm_add_ps(_mm256_castps256_ps128(a), _mm256_extractf128_ps(a, 1));
  const __m128 s2 = _mm_add_ps(s4, _mm_movehl_ps(s4, s4));
  return _mm_cvtss_f32(_mm_add_ss(s2, _mm_shuffle_ps(s2, s2, 1)));
}
RSSLAM_AVX2 inline __m256 RowTimesPoint(const float* R_row, float t, __m256 x, __m256 y,
                                        __m256 z) {  // R_row · p + t
  return _mm256_fmadd_ps(
      Set(R_row[0]), x,
      _mm256_fmadd_ps(Set(R_row[1]), y, _mm256_fmadd_ps(Set(R_row[2]), z, Set(t))));
}
// (I, gx, gy) of points k..k+7 from their 4-float samples: a 4×4 transpose per 128-bit half.
// (Lambdas would not inherit the target attribute, hence the small helpers.)
RSSLAM_AVX2 inline __m256 SamplePair(const float* smp, int k) {  // points k and k + 4
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_load_ps(smp + 4 * k)),
                              _mm_load_ps(smp + 4 * (k + 4)), 1);
}
RSSLAM_AVX2 inline void ToLanes(const float* smp, __m256* s, __m256* su, __m256* sv) {
  const __m256 t0 = SamplePair(smp, 0), t1 = SamplePair(smp, 1), t2 = SamplePair(smp, 2),
               t3 = SamplePair(smp, 3);
  const __m256 u0 = _mm256_unpacklo_ps(t0, t1), u1 = _mm256_unpackhi_ps(t0, t1);
  const __m256 u2 = _mm256_unpacklo_ps(t2, t3), u3 = _mm256_unpackhi_ps(t2, t3);
  *s = _mm256_shuffle_ps(u0, u2, _MM_SHUFFLE(1, 0, 1, 0));
  *su = _mm256_shuffle_ps(u0, u2, _MM_SHUFFLE(3, 2, 3, 2));
  *sv = _mm256_shuffle_ps(u1, u3, _MM_SHUFFLE(1, 0, 1, 0));
}

// Over 80 lines on purpose: a SIMD kernel, its three phases fused in one chunk loop.
template <int N>
RSSLAM_AVX2 __attribute__((noinline)) void RunLevelKernel(const LevelKernelInputs& in,
                                                          LevelKernelSums<N>* out) {
  constexpr int kNumH = LevelKernelSums<N>::kNumH;
  constexpr int kChunk = 256;
  constexpr int kPrefetchAhead = 32;
  static_assert(kTrackingLanes == 8, "one __m256 per lane block");
  alignas(32) int off[kChunk];
  alignas(32) float wx[kChunk], wy[kChunk], smp[4 * kChunk];
  alignas(32) float c_xn[kChunk], c_yn[kChunk], c_iz[kChunk], c_in[kChunk];
  const size_t row4 = 4 * static_cast<size_t>(in.width);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i n_i = _mm256_set1_epi32(in.n);
  const __m256 one = Set(1.0f), zero = _mm256_setzero_ps(), k = Set(in.huber_k);
  const __m256 inf = Set(std::numeric_limits<float>::infinity());

  for (int c0 = 0; c0 < in.n; c0 += kChunk) {
    const int cn = PadToLanes(std::min(kChunk, in.n - c0));

    // A: as the baseline; `c_in` holds the lane mask's bits.
    for (int i = 0; i < cn; i += kTrackingLanes) {
      const int gi = c0 + i;
      const __m256 x = _mm256_loadu_ps(in.x + gi), y = _mm256_loadu_ps(in.y + gi),
                   z = _mm256_loadu_ps(in.z + gi);
      const __m256 qx = RowTimesPoint(in.R[0], in.t[0], x, y, z);
      const __m256 qy = RowTimesPoint(in.R[1], in.t[1], x, y, z);
      const __m256 qz = RowTimesPoint(in.R[2], in.t[2], x, y, z);
      const __m256 iz = _mm256_div_ps(one, _mm256_max_ps(qz, Set(1e-6f)));
      const __m256 xn = _mm256_mul_ps(qx, iz), yn = _mm256_mul_ps(qy, iz);
      const __m256 u = _mm256_fmadd_ps(Set(in.fx), xn, Set(in.cx));
      const __m256 v = _mm256_fmadd_ps(Set(in.fy), yn, Set(in.cy));
      const __m256 real = _mm256_castsi256_ps(
          _mm256_cmpgt_epi32(n_i, _mm256_add_epi32(lane, _mm256_set1_epi32(gi))));
      const __m256 ins =
          _mm256_and_ps(_mm256_and_ps(_mm256_and_ps(Lt(Set(1e-6f), qz), Lt(one, u)),
                                      _mm256_and_ps(Lt(one, v), Lt(u, Set(in.u_max)))),
                        _mm256_and_ps(Lt(v, Set(in.v_max)), real));
      const __m256 uc = _mm256_blendv_ps(Set(1.5f), u, ins);
      const __m256 vc = _mm256_blendv_ps(Set(1.5f), v, ins);
      const __m256i ix = _mm256_cvttps_epi32(uc), iy = _mm256_cvttps_epi32(vc);
      _mm256_store_ps(wx + i, _mm256_sub_ps(uc, _mm256_cvtepi32_ps(ix)));
      _mm256_store_ps(wy + i, _mm256_sub_ps(vc, _mm256_cvtepi32_ps(iy)));
      _mm256_store_si256(reinterpret_cast<__m256i*>(off + i),
                         _mm256_add_epi32(_mm256_mullo_epi32(iy, _mm256_set1_epi32(in.width)), ix));
      _mm256_store_ps(c_xn + i, _mm256_and_ps(ins, xn));
      _mm256_store_ps(c_yn + i, _mm256_and_ps(ins, yn));
      _mm256_store_ps(c_iz + i, _mm256_and_ps(ins, iz));
      _mm256_store_ps(c_in + i, ins);
    }

    // B: bilinear (I, gx, gy, 0): both rows of the cell in one 256-bit load each.
    for (int i = 0; i < cn; ++i) {
      if (i + kPrefetchAhead < cn) {
        const float* pf = in.igg + 4 * static_cast<size_t>(off[i + kPrefetchAhead]);
        __builtin_prefetch(pf);
        __builtin_prefetch(pf + row4);
      }
      const float* p0 = in.igg + 4 * static_cast<size_t>(off[i]);
      const __m256 r0 = _mm256_loadu_ps(p0), r1 = _mm256_loadu_ps(p0 + row4);
      const __m256 rows = _mm256_fmadd_ps(Set(wy[i]), _mm256_sub_ps(r1, r0), r0);
      const __m128 left = _mm256_castps256_ps128(rows), right = _mm256_extractf128_ps(rows, 1);
      _mm_store_ps(smp + 4 * i, _mm_fmadd_ps(_mm_set1_ps(wx[i]), _mm_sub_ps(right, left), left));
    }

    // C: as the baseline, lane masks applied bitwise.
    __m256 h[kNumH], gg[N];
    for (__m256& e : h) e = zero;
    for (__m256& e : gg) e = zero;
    __m256 cost = zero, r2 = zero, isum = zero, i2sum = zero, num = zero, good = zero;
    for (int i = 0; i < cn; i += kTrackingLanes) {
      const int gi = c0 + i;
      __m256 s, su, sv;
      ToLanes(smp + 4 * i, &s, &su, &sv);
      const __m256 valid = _mm256_and_ps(_mm256_load_ps(c_in + i),
                                         Lt(Abs(_mm256_add_ps(_mm256_add_ps(s, su), sv)), inf));
      const __m256 ikf = _mm256_loadu_ps(in.intensity + gi);
      const __m256 r = _mm256_and_ps(  // eq. 2.17
          valid, _mm256_sub_ps(_mm256_fmadd_ps(Set(in.a), ikf, Set(in.b)), s));
      const __m256 gu = _mm256_and_ps(valid, su), gv = _mm256_and_ps(valid, sv);
      const __m256 gx = _mm256_mul_ps(Set(in.fx), gu), gy = _mm256_mul_ps(Set(in.fy), gv);
      const __m256 xn = _mm256_load_ps(c_xn + i), yn = _mm256_load_ps(c_yn + i);
      const __m256 iz = _mm256_load_ps(c_iz + i);
      const __m256 rr = _mm256_mul_ps(r, r);
      const __m256 g2 = _mm256_fmadd_ps(gu, gu, _mm256_mul_ps(gv, gv));
      good = _mm256_add_ps(
          good, _mm256_and_ps(_mm256_and_ps(valid, one),
                              Lt(rr, _mm256_fmadd_ps(Set(in.diff_g), g2, Set(in.diff_c)))));
      num = _mm256_add_ps(num, _mm256_and_ps(valid, one));
      r2 = _mm256_add_ps(r2, rr);
      const __m256 ikf_v = _mm256_and_ps(valid, ikf);
      isum = _mm256_add_ps(isum, ikf_v);
      i2sum = _mm256_fmadd_ps(ikf_v, ikf_v, i2sum);
      const __m256 t0 = Set(in.t[0]), t1 = Set(in.t[1]), t2 = Set(in.t[2]);
      const __m256 drdd =
          _mm256_mul_ps(_mm256_fmadd_ps(gx, _mm256_fnmadd_ps(t2, xn, t0),
                                        _mm256_mul_ps(gy, _mm256_fnmadd_ps(t2, yn, t1))),
                        _mm256_mul_ps(iz, _mm256_loadu_ps(in.z + gi)));
      const __m256 inv_var = _mm256_div_ps(  // eq. 2.16
          one, _mm256_fmadd_ps(_mm256_mul_ps(Set(in.var_weight), _mm256_loadu_ps(in.var + gi)),
                               _mm256_mul_ps(drdd, drdd), Set(in.two_sigma_i_sq)));
      const __m256 e = _mm256_mul_ps(Abs(r), _mm256_sqrt_ps(inv_var));  // eq. 2.15
      const __m256 ek = _mm256_min_ps(e, k);
      const __m256 w =
          _mm256_and_ps(valid, _mm256_mul_ps(_mm256_div_ps(k, _mm256_max_ps(e, k)), inv_var));
      cost = _mm256_add_ps(
          cost, _mm256_and_ps(valid, _mm256_fmadd_ps(_mm256_mul_ps(Set(0.5f), ek), ek,
                                                     _mm256_mul_ps(k, _mm256_sub_ps(e, ek)))));
      __m256 j[N];
      j[0] = _mm256_mul_ps(iz, gx);
      j[1] = _mm256_mul_ps(iz, gy);
      j[2] = _mm256_mul_ps(_mm256_sub_ps(zero, _mm256_fmadd_ps(gx, xn, _mm256_mul_ps(gy, yn))), iz);
      const __m256 xy = _mm256_mul_ps(xn, yn);
      j[3] = _mm256_sub_ps(
          zero, _mm256_fmadd_ps(gx, xy, _mm256_mul_ps(gy, _mm256_fmadd_ps(yn, yn, one))));
      j[4] = _mm256_fmadd_ps(gx, _mm256_fmadd_ps(xn, xn, one), _mm256_mul_ps(gy, xy));
      j[5] = _mm256_fmsub_ps(gy, xn, _mm256_mul_ps(gx, yn));
      if constexpr (N == 8) {
        j[6] = _mm256_sub_ps(zero, ikf);
        j[7] = Set(-1.0f);
      }
      const __m256 wr = _mm256_mul_ps(w, r);
      int m = 0;
      for (int p = 0; p < N; ++p) {
        const __m256 wj = _mm256_mul_ps(w, j[p]);
        gg[p] = _mm256_fmadd_ps(j[p], wr, gg[p]);
        for (int q = p; q < N; ++q) {
          h[m] = _mm256_fmadd_ps(wj, j[q], h[m]);
          ++m;
        }
      }
    }
    for (int m = 0; m < kNumH; ++m) out->h[m] += Sum(h[m]);
    for (int p = 0; p < N; ++p) out->g[p] += Sum(gg[p]);
    out->cost += Sum(cost);
    out->r2 += Sum(r2);
    out->i += Sum(isum);
    out->i2 += Sum(i2sum);
    out->num += static_cast<int>(Sum(num));
    out->good += static_cast<int>(Sum(good));
  }
}

#undef RSSLAM_AVX2

}  // namespace avx2
#endif  // RSSLAM_TRACKING_AVX2

template <int N>
void ToNormalEquations(const LevelKernelSums<N>& s, SE3Tracker::NormalEquations* ne) {
  ne->H.setZero();
  ne->g.setZero();
  int m = 0;
  for (int p = 0; p < N; ++p) {
    ne->g(p) = -s.g[p];  // g = Σ w J r = −Σ w J' r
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

template <int N>
void RunKernel(bool use_avx2, const LevelKernelInputs& in, LevelKernelSums<N>* out) {
#if RSSLAM_TRACKING_AVX2
  if (use_avx2) return avx2::RunLevelKernel<N>(in, out);
#endif
  (void)use_avx2;
  RunLevelKernel<N>(in, out);
}

bool Finite(const SE3& T) {
  return T.translation().allFinite() && T.so3().quaternion().coeffs().allFinite();
}

}  // namespace

SE3Tracker::NormalEquations SE3Tracker::Evaluate(const TrackingReferenceLevel& ref,
                                                 const TrackingFrameLevel& frame, const SE3& T_f_kf,
                                                 const AffineBrightness& affine) const {
  RSSLAM_CHECK(!frame.empty());
  LevelKernelInputs in;
  SetPointKernelInputs(ref, frame, options_, &in);
  ToFloatWarp(T_f_kf.rotationMatrix(), T_f_kf.translation(), in.R, in.t);
  in.a = static_cast<float>(affine.a);
  in.b = static_cast<float>(affine.b);

  NormalEquations ne;
  double r2 = 0, i_sum = 0, i2_sum = 0;
  const bool use_avx2 = options_.allow_avx2 && Avx2KernelAvailable();
  if (options_.estimate_affine) {
    LevelKernelSums<8> s;
    RunKernel(use_avx2, in, &s);
    ToNormalEquations(s, &ne);
    r2 = s.r2, i_sum = s.i, i2_sum = s.i2;
  } else {
    LevelKernelSums<6> s;
    RunKernel(use_avx2, in, &s);
    ToNormalEquations(s, &ne);
    r2 = s.r2, i_sum = s.i, i2_sum = s.i2;
  }
  ne.dim = options_.estimate_affine ? 8 : 6;
  const int m = ne.num_residuals;
  if (m > 1) {
    const double mean_i = i_sum / m;
    const double contrast_var = std::max(0.0, i2_sum / m - mean_i * mean_i) * affine.a * affine.a;
    ne.residual_to_contrast = contrast_var > 0 ? (r2 / m) / (2.0 * contrast_var)
                                               : std::numeric_limits<double>::infinity();
  }
  return ne;
}

namespace {

// SE3Tracker's parameters for the shared Levenberg–Marquardt driver (levenberg_marquardt.h):
// θ = (δ ∈ se(3) of T_f_kf, left perturbation[, a, b]).
class Se3Problem {
 public:
  static constexpr int kMaxDim = 8;
  Se3Problem(const SE3Tracker& tracker, const TrackingReference& reference,
             const TrackingFrame& frame, const SE3& T_f_kf, const AffineBrightness& ab)
      : tracker_(tracker), reference_(reference), frame_(frame), T_f_kf_(T_f_kf), ab_(ab) {}

  int Dim() const { return tracker_.options().estimate_affine ? 8 : 6; }
  bool StartLevel(int lvl) {
    lvl_ = lvl;
    ne_ = tracker_.Evaluate(reference_.level(lvl), frame_.level(lvl), T_f_kf_, ab_);
    return !TooFew(ne_);
  }
  template <class M, class V>
  void System(M* A, V* b) const {
    *A = ne_.H.topLeftCorner(Dim(), Dim());
    *b = -ne_.g.head(Dim());
  }
  double CostSum() const { return ne_.cost_sum; }
  double DataCost() const { return ne_.cost_sum / ne_.num_residuals; }
  const SE3Tracker::NormalEquations& current() const { return ne_; }
  template <class V>
  double TryStep(const V& delta) {
    T_new_ = SE3::Exp(delta.template head<6>()) * T_f_kf_;
    ab_new_ = ab_;
    if (Dim() == 8) {
      ab_new_.a += delta(6);
      ab_new_.b += delta(7);
    }
    ne_new_ = tracker_.Evaluate(reference_.level(lvl_), frame_.level(lvl_), T_new_, ab_new_);
    return TooFew(ne_new_) ? INFINITY : ne_new_.cost_sum / ne_new_.num_residuals;
  }
  void AcceptStep() {
    T_f_kf_ = T_new_;
    ab_ = ab_new_;
    ne_ = std::move(ne_new_);
  }
  template <class V>
  double StepSizeSq(const V& delta) const {
    return delta.squaredNorm();
  }

  const SE3& T_f_kf() const { return T_f_kf_; }
  const AffineBrightness& affine() const { return ab_; }

 private:
  bool TooFew(const SE3Tracker::NormalEquations& ne) const {
    return TooFewResiduals(tracker_.options(), frame_.level(lvl_), ne.num_residuals, ne.cost_sum);
  }

  const SE3Tracker& tracker_;
  const TrackingReference& reference_;
  const TrackingFrame& frame_;
  int lvl_ = 0;
  SE3 T_f_kf_, T_new_;
  AffineBrightness ab_, ab_new_;
  SE3Tracker::NormalEquations ne_, ne_new_;
};

}  // namespace

SE3TrackingResult SE3Tracker::Track(const TrackingReference& reference, const TrackingFrame& frame,
                                    const SE3& T_kf_f_guess, const AffineBrightness& affine_guess) {
  const Options& o = options_;
  CheckTrackingInputs(o, reference, frame, "SE3 tracker");
  SE3TrackingResult result;
  Se3Problem problem(*this, reference, frame, T_kf_f_guess.Inverse(), affine_guess);
  const bool ok = RunLevenbergMarquardt(o, &problem, &result.levels);
  const SE3& T_f_kf = problem.T_f_kf();
  result.affine = problem.affine();
  if (!ok || !Finite(T_f_kf)) {
    result.T_kf_f = Finite(T_f_kf) ? T_f_kf.Inverse() : T_kf_f_guess;
    result.lost = true;
    result.loss = TrackingLoss::kDiverged;
    result.final_cost = std::numeric_limits<double>::infinity();
    return result;
  }
  result.T_kf_f = T_f_kf.Inverse();
  FinishTrackingResult(o, reference, frame, problem.current(), &result);
  return result;
}

}  // namespace rsslam
