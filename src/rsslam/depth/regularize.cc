#include "rsslam/depth/regularize.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "rsslam/util/parallel_rows.h"
#include "rsslam/image/gradient.h"
#include "rsslam/util/simd.h"

// The window loops are written once on vector extensions and compiled twice (util/simd.h): every
// lane adds its window's terms in the order of the plain per-pixel loop (rows top to bottom,
// columns left to right), so both give its results bit for bit (ReferenceRegularize in
// depth_test.cc).

namespace rsslam::depth {

namespace {

using simd::F4;
using simd::F8;
using simd::I4;
using simd::I8;

// Columns of padding either side of a buffered row: the window reaches `radius` (≤ 5) left of
// the first pixel and radius + lanes − 1 right of the last lane block's first pixel.
constexpr int kPadLeft = 8, kPadRight = 16;
// Rows per buffered block: the window's 2r extra rows are re-prepared for every block.
constexpr int kBlockRows = 16;
// validity (≤ 255) in the low 16 bits, 1 per valid pixel above: one integer sum gives both the
// window's validity sum and its count of valid pixels (≤ 121 pixels × 255 < 2¹⁶).
constexpr int32_t kValidBit = 1 << 16;

// One block of rows of the depth map, prepared so the window loop needs no branch: invalid and
// out-of-image pixels carry weight 0 and a variance of +∞ (so no neighbour test can count them
// as incompatible: diff² > c (var + ∞) is false for every diff).
struct RowBuffers {
  int stride = 0;
  std::vector<uint8_t> valid;           // 0/1
  std::vector<float> idepth, var;       // idepth (0 where invalid), variance (+∞ where invalid)
  std::vector<float> w, wd;             // 1/var and idepth/var (0 where invalid)
  std::vector<int32_t> validity_count;  // validity + kValidBit where valid, else 0
  std::vector<uint8_t> candidate;       // one row: FillHoles' candidate centres
  void Resize(int width, int rows) {
    stride = kPadLeft + width + kPadRight;
    const size_t n = static_cast<size_t>(stride) * rows;
    if (valid.size() >= n && candidate.size() == static_cast<size_t>(stride)) return;
    valid.assign(n, 0);
    idepth.assign(n, 0.0f);
    var.assign(n, std::numeric_limits<float>::infinity());
    w.assign(n, 0.0f);
    wd.assign(n, 0.0f);
    validity_count.assign(n, 0);
    candidate.assign(stride, 0);
  }
};

struct KernelArgs {
  const DepthMap* dm = nullptr;  // read only during the parallel pass
  float* smoothed = nullptr;     // Regularize writes its rows' idepth_smoothed directly
  int radius = 2;
  float compatible_sigmas2 = 1.0f;
  bool remove_occlusions = false;
  int min_validity_sum = 0;
  // FillHoles only:
  const ImageF* image = nullptr;
  float min_gradient2 = 0.0f;
  int blacklist_min = 0;
};

// Deferred writes of one thread: rows are prepared from the unmodified map while other threads
// run, so changes of `valid` and of filled pixels are applied after the parallel pass.
struct ThreadOutput {
  RowBuffers rows;
  std::vector<int> dropped;                   // Regularize
  std::vector<std::pair<int, float>> filled;  // FillHoles: index, inverse depth
};

inline bool AnySet(const uint8_t* p, int lanes) {
  if (lanes == 8) {
    uint64_t v;
    std::memcpy(&v, p, sizeof v);
    return v != 0;
  }
  uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v != 0;
}

// Buffers image rows [row0, row0 + rows) (kPadLeft columns of padding keep their initial
// invalid values). The divisions are those of the plain loop: 1.0f / var, then × idepth.
template <class VF, class VI>
[[gnu::always_inline]] inline void PrepareRows(const DepthMap& dm, int row0, int rows,
                                               bool with_values, RowBuffers* b) {
  constexpr int L = sizeof(VF) / sizeof(float);
  const int w = dm.width;
  for (int r = 0; r < rows; ++r) {
    const size_t src = static_cast<size_t>(row0 + r) * w;
    const size_t dst = static_cast<size_t>(r) * b->stride + kPadLeft;
    const uint8_t* valid = dm.valid.data() + src;
    const uint8_t* validity = dm.validity.data() + src;
    const float* idepth = dm.idepth.data() + src;
    const float* var = dm.idepth_var.data() + src;
    std::memcpy(b->valid.data() + dst, valid, w);
    int x = 0;
    for (; x + L <= w; x += L) {
      VI ok, vy;
      for (int k = 0; k < L; ++k) {
        ok[k] = valid[x + k] != 0 ? -1 : 0;
        vy[k] = validity[x + k];
      }
      VF d, v;
      std::memcpy(&d, idepth + x, sizeof d);
      std::memcpy(&v, var + x, sizeof v);
      const VF one = VF{} + 1.0f, inf = VF{} + std::numeric_limits<float>::infinity();
      const VF v_safe = (VF)(((VI)v & ok) | ((VI)one & ~ok));
      const VF inv = one / v_safe;
      const VF wn = (VF)((VI)inv & ok), wd = (VF)((VI)(inv * d) & ok);
      const VI vc = (vy + kValidBit) & ok;
      std::memcpy(b->w.data() + dst + x, &wn, sizeof wn);
      std::memcpy(b->wd.data() + dst + x, &wd, sizeof wd);
      std::memcpy(b->validity_count.data() + dst + x, &vc, sizeof vc);
      if (with_values) {
        const VF d_m = (VF)((VI)d & ok), v_m = (VF)(((VI)v & ok) | ((VI)inf & ~ok));
        std::memcpy(b->idepth.data() + dst + x, &d_m, sizeof d_m);
        std::memcpy(b->var.data() + dst + x, &v_m, sizeof v_m);
      }
    }
    for (; x < w; ++x) {
      const bool ok = valid[x] != 0;
      const float inv = 1.0f / (ok ? var[x] : 1.0f);
      b->w[dst + x] = ok ? inv : 0.0f;
      b->wd[dst + x] = ok ? inv * idepth[x] : 0.0f;
      b->validity_count[dst + x] = ok ? validity[x] + kValidBit : 0;
      if (with_values) {
        b->idepth[dst + x] = ok ? idepth[x] : 0.0f;
        b->var[dst + x] = ok ? var[x] : std::numeric_limits<float>::infinity();
      }
    }
  }
}

// Regularize over image rows [y0, y1), lane blocks of consecutive centre pixels.
template <class VF, class VI>
[[gnu::always_inline]] inline void RegularizeRows(const KernelArgs& a, int y0, int y1,
                                                  ThreadOutput* out) {
  constexpr int L = sizeof(VF) / sizeof(float);
  const DepthMap& dm = *a.dm;
  const int w = dm.width, h = dm.height, r = a.radius;
  RowBuffers& b = out->rows;
  float* smoothed = a.smoothed;
  for (int by = y0; by < y1; by += kBlockRows) {
    const int by1 = std::min(y1, by + kBlockRows);
    const int row0 = std::max(0, by - r), row1 = std::min(h, by1 + r);
    b.Resize(w, kBlockRows + 2 * r);
    PrepareRows<VF, VI>(dm, row0, row1 - row0, true, &b);
    const int s = b.stride;
    for (int y = by; y < by1; ++y) {
      const int ya = std::max(0, y - r) - row0, yb = std::min(h - 1, y + r) - row0;
      const int yc = (y - row0) * s + kPadLeft;
      for (int x0 = 0; x0 < w; x0 += L) {
        if (!AnySet(b.valid.data() + yc + x0, L)) continue;
        VF d, var;
        std::memcpy(&d, b.idepth.data() + yc + x0, sizeof d);
        std::memcpy(&var, b.var.data() + yc + x0, sizeof var);
        const VF c = VF{} + a.compatible_sigmas2;
        VF sum_w = VF{}, sum_wd = VF{};
        VI occluding = VI{}, incompatible = VI{}, validity_count = VI{};
        for (int yy = ya; yy <= yb; ++yy) {
          const int row = yy * s + kPadLeft + x0;
          for (int j = row - r; j <= row + r; ++j) {
            VF dn, vn, wn, wdn;
            VI vc;
            std::memcpy(&dn, b.idepth.data() + j, sizeof dn);
            std::memcpy(&vn, b.var.data() + j, sizeof vn);
            std::memcpy(&wn, b.w.data() + j, sizeof wn);
            std::memcpy(&wdn, b.wd.data() + j, sizeof wdn);
            std::memcpy(&vc, b.validity_count.data() + j, sizeof vc);
            validity_count += vc;
            const VF diff = dn - d;
            const VI inc = diff * diff > c * (var + vn);  // never true for invalid neighbours
            incompatible -= inc;
            occluding -= inc & (diff > VF{});  // a closer surface next to this pixel
            sum_w += (VF)((VI)wn & ~inc);
            sum_wd += (VF)((VI)wdn & ~inc);
          }
        }
        const VF mean = sum_wd / sum_w;  // the centre itself is always compatible
        for (int k = 0; k < L && x0 + k < w; ++k) {
          if (!b.valid[yc + x0 + k]) continue;
          const int i = dm.index(x0 + k, y);
          const int num_valid = validity_count[k] >> 16;
          const int validity_sum = validity_count[k] & (kValidBit - 1);
          const int not_occluding = num_valid - incompatible[k];
          const bool occluded = a.remove_occlusions && occluding[k] > not_occluding;
          if (validity_sum < a.min_validity_sum || occluded) {
            out->dropped.push_back(i);
            continue;
          }
          smoothed[i] = mean[k];
        }
      }
    }
  }
}

// FillHoles over image rows [y0, y1).
template <class VF, class VI>
[[gnu::always_inline]] inline void FillHolesRows(const KernelArgs& a, int y0, int y1,
                                                 ThreadOutput* out) {
  constexpr int L = sizeof(VF) / sizeof(float);
  const DepthMap& dm = *a.dm;
  const int w = dm.width, h = dm.height, r = a.radius;
  RowBuffers& b = out->rows;
  for (int by = y0; by < y1; by += kBlockRows) {
    const int by1 = std::min(y1, by + kBlockRows);
    const int row0 = std::max(0, by - r), row1 = std::min(h, by1 + r);
    b.Resize(w, kBlockRows + 2 * r);
    PrepareRows<VF, VI>(dm, row0, row1 - row0, false, &b);
    const int s = b.stride;
    uint8_t* cand = b.candidate.data() + kPadLeft;
    for (int y = by; y < by1; ++y) {
      const uint8_t* valid = dm.valid.data() + static_cast<size_t>(y) * w;
      const int8_t* blacklist = dm.blacklist.data() + static_cast<size_t>(y) * w;
      // Candidates (a NaN gradient is none). Interior columns with GradientAt's central
      // differences written out, so the row vectorises; the rest through GradientNorm2At.
      int x_in0 = 0, x_in1 = 0;  // interior columns [x_in0, x_in1)
      if (w >= 2 && h >= 2) {
        x_in0 = 1;
        x_in1 = w - 1;
        const ImageF& im = *a.image;
        const float* r = im.row(y);
        const float* up = im.row(y > 0 ? y - 1 : y);
        const float* dn = im.row(y < h - 1 ? y + 1 : y);
        const float yscale = (y > 0 && y < h - 1) ? 0.5f : 1.0f;
        for (int x = x_in0; x < x_in1; ++x) {
          const float gx = 0.5f * (r[x + 1] - r[x - 1]), gy = yscale * (dn[x] - up[x]);
          cand[x] = (valid[x] == 0) & (blacklist[x] >= a.blacklist_min) &
                    (gx * gx + gy * gy >= a.min_gradient2);
        }
      }
      for (int x = 0; x < w; x = x + 1 == x_in0 ? x_in1 : x + 1) {
        cand[x] = !valid[x] && blacklist[x] >= a.blacklist_min &&
                  GradientNorm2At(*a.image, x, y) >= a.min_gradient2;
      }
      const int ya = std::max(0, y - r) - row0, yb = std::min(h - 1, y + r) - row0;
      for (int x0 = 0; x0 < w; x0 += L) {
        if (!AnySet(cand + x0, L)) continue;
        VF sum_w = VF{}, sum_wd = VF{};
        VI validity_count = VI{};
        for (int yy = ya; yy <= yb; ++yy) {
          const int row = yy * s + kPadLeft + x0;
          for (int j = row - r; j <= row + r; ++j) {
            VF wn, wdn;
            VI vc;
            std::memcpy(&wn, b.w.data() + j, sizeof wn);
            std::memcpy(&wdn, b.wd.data() + j, sizeof wdn);
            std::memcpy(&vc, b.validity_count.data() + j, sizeof vc);
            validity_count += vc;
            sum_w += wn;
            sum_wd += wdn;
          }
        }
        const VF mean = sum_wd / sum_w;
        for (int k = 0; k < L && x0 + k < w; ++k) {
          if (!cand[x0 + k]) continue;
          const int validity_sum = validity_count[k] & (kValidBit - 1);
          if (validity_sum < a.min_validity_sum || !(sum_w[k] > 0)) continue;
          out->filled.emplace_back(dm.index(x0 + k, y), mean[k]);
        }
      }
    }
    // The candidate row's padding stays 0 (only [0, w) is written).
  }
}

void RegularizeRowsBaseline(const KernelArgs& a, int y0, int y1, ThreadOutput* out) {
  RegularizeRows<F4, I4>(a, y0, y1, out);
}
void FillHolesRowsBaseline(const KernelArgs& a, int y0, int y1, ThreadOutput* out) {
  FillHolesRows<F4, I4>(a, y0, y1, out);
}

#if RSSLAM_AVX2_TARGET
__attribute__((target("avx2"))) void RegularizeRowsAvx2(const KernelArgs& a, int y0, int y1,
                                                        ThreadOutput* out) {
  RegularizeRows<F8, I8>(a, y0, y1, out);
}
__attribute__((target("avx2"))) void FillHolesRowsAvx2(const KernelArgs& a, int y0, int y1,
                                                       ThreadOutput* out) {
  FillHolesRows<F8, I8>(a, y0, y1, out);
}
#endif

bool UseAvx2(const RegularizeOptions& o) { return o.allow_avx2 && RegularizeAvx2Available(); }

}  // namespace

bool RegularizeAvx2Available() { return simd::CpuHasAvx2(); }

int Regularize(const RegularizeOptions& o, bool remove_occlusions, int num_threads,
               DepthMap* depth) {
  DepthMap& dm = *depth;
  KernelArgs a;
  a.dm = &dm;
  a.smoothed = dm.idepth_smoothed.data();
  a.radius = o.radius;
  a.compatible_sigmas2 = o.compatible_sigmas2;
  a.remove_occlusions = remove_occlusions;
  a.min_validity_sum = o.keep_min_validity_sum;
  std::vector<ThreadOutput> out(std::max(1, num_threads));
  const bool avx2 = UseAvx2(o);
  ParallelRows(dm.height, num_threads, [&](int t, int y0, int y1) {
#if RSSLAM_AVX2_TARGET
    if (avx2) return RegularizeRowsAvx2(a, y0, y1, &out[t]);
#endif
    (void)avx2;
    RegularizeRowsBaseline(a, y0, y1, &out[t]);
  });
  int dropped = 0;
  for (const ThreadOutput& t : out) {
    for (const int i : t.dropped) dm.valid[i] = 0;
    dropped += static_cast<int>(t.dropped.size());
  }
  return dropped;
}

int FillHoles(const Frame& kf_frame, const RegularizeOptions& o, float min_gradient,
              int blacklist_min, int num_threads, DepthMap* depth) {
  DepthMap& dm = *depth;
  KernelArgs a;
  a.dm = &dm;
  a.radius = o.radius;
  a.min_validity_sum = o.fill_min_validity_sum;
  a.image = &kf_frame.image(0);
  a.min_gradient2 = min_gradient * min_gradient;
  a.blacklist_min = blacklist_min;
  std::vector<ThreadOutput> out(std::max(1, num_threads));
  const bool avx2 = UseAvx2(o);
  ParallelRows(dm.height, num_threads, [&](int t, int y0, int y1) {
#if RSSLAM_AVX2_TARGET
    if (avx2) return FillHolesRowsAvx2(a, y0, y1, &out[t]);
#endif
    (void)avx2;
    FillHolesRowsBaseline(a, y0, y1, &out[t]);
  });
  int filled = 0;
  for (const ThreadOutput& t : out) {
    for (const auto& [i, d] : t.filled) {
      dm.valid[i] = 1;
      dm.idepth[i] = dm.idepth_smoothed[i] = d;
      dm.idepth_var[i] = o.fill_var;
      dm.validity[i] = 0;
    }
    filled += static_cast<int>(t.filled.size());
  }
  return filled;
}

}  // namespace rsslam::depth
