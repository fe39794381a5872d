#include "rsslam/image/sample.h"

#include <algorithm>
#include <cstring>

#include "rsslam/util/simd.h"

// The loop is written once on vector extensions and compiled twice (util/simd.h): each lane does
// ImageF::Bilinear's operations in its order, so both give its results bit for bit (image_test.cc
// checks that).

namespace rsslam {
namespace {

using simd::F4;
using simd::F8;
using simd::I4;
using simd::I8;

float SampleOne(const ImageF& image, float x, float y, uint8_t* inside) {
  const float max_x = static_cast<float>(image.width() - 1);
  const float max_y = static_cast<float>(image.height() - 1);
  if (inside) *inside = x >= 0 && y >= 0 && x <= max_x && y <= max_y;
  return image.Bilinear(std::clamp(x, 0.0f, max_x), std::clamp(y, 0.0f, max_y));
}

// Lanes k … k+L−1; the clamps are std::clamp's comparisons (v < lo ? lo : hi < v ? hi : v).
template <class VF, class VI>
[[gnu::always_inline]] inline void SampleBlock(const ImageF& image, const float* xs,
                                               const float* ys, float* out, uint8_t* inside) {
  constexpr int L = sizeof(VF) / sizeof(float);
  const int w = image.width(), h = image.height(), stride = image.stride();
  const VF zero = VF{}, one = zero + 1.0f;
  const VF max_x = zero + static_cast<float>(w - 1), max_y = zero + static_cast<float>(h - 1);
  VF x, y;
  std::memcpy(&x, xs, sizeof x);
  std::memcpy(&y, ys, sizeof y);
  if (inside) {
    const VI in = (x >= zero) & (y >= zero) & (x <= max_x) & (y <= max_y);
    for (int l = 0; l < L; ++l) inside[l] = in[l] != 0;
  }
  VF cx = x < zero ? zero : x, cy = y < zero ? zero : y;
  cx = max_x < cx ? max_x : cx;
  cy = max_y < cy ? max_y : cy;
  VI ix = __builtin_convertvector(cx, VI), iy = __builtin_convertvector(cy, VI);
  ix = ix >= w - 1 ? VI{} + (w - 2) : ix;
  iy = iy >= h - 1 ? VI{} + (h - 2) : iy;
  const VF fx = cx - __builtin_convertvector(ix, VF), fy = cy - __builtin_convertvector(iy, VF);
  const VI at = iy * stride + ix;
  const float* data = image.row(0);
  VF p00, p01, p10, p11;  // lane by lane: on the CPUs measured, faster than AVX2's gather
  for (int l = 0; l < L; ++l) {
    const float* r0 = data + at[l];
    p00[l] = r0[0];
    p01[l] = r0[1];
    p10[l] = r0[stride];
    p11[l] = r0[stride + 1];
  }
  const VF v = (one - fy) * ((one - fx) * p00 + fx * p01) + fy * ((one - fx) * p10 + fx * p11);
  std::memcpy(out, &v, sizeof v);
}

template <class VF, class VI>
[[gnu::always_inline]] inline void SampleLoop(const ImageF& image, const float* x, const float* y,
                                              int n, float* out, uint8_t* inside) {
  constexpr int L = sizeof(VF) / sizeof(float);
  int k = 0;
  for (; k + L <= n; k += L) {
    SampleBlock<VF, VI>(image, x + k, y + k, out + k, inside ? inside + k : nullptr);
  }
  for (; k < n; ++k) out[k] = SampleOne(image, x[k], y[k], inside ? inside + k : nullptr);
}

void SampleBaseline(const ImageF& image, const float* x, const float* y, int n, float* out,
                    uint8_t* inside) {
  SampleLoop<F4, I4>(image, x, y, n, out, inside);
}

#if RSSLAM_AVX2_TARGET
__attribute__((target("avx2"))) void SampleAvx2(const ImageF& image, const float* x, const float* y,
                                                int n, float* out, uint8_t* inside) {
  SampleLoop<F8, I8>(image, x, y, n, out, inside);
}
#endif

}  // namespace

void SampleBilinearClamped(const ImageF& image, const float* x, const float* y, int n, float* out,
                           uint8_t* inside, bool allow_avx2) {
  RSSLAM_CHECK(image.width() >= 2 && image.height() >= 2);
#if RSSLAM_AVX2_TARGET
  if (allow_avx2 && simd::CpuHasAvx2()) return SampleAvx2(image, x, y, n, out, inside);
#else
  (void)allow_avx2;
#endif
  SampleBaseline(image, x, y, n, out, inside);
}

}  // namespace rsslam
