// The vectorised regularisation (regularize.cc) against the plain per-pixel loops it replaces,
// kept here as the reference: on random maps with invalid pixels, NaN and infinite values,
// several window radii, map sizes smaller than the window and than a lane block, both kernels
// and several thread counts, every output array must be the same bit for bit.
#include "rsslam/depth/regularize.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/image/gradient.h"

namespace rsslam::depth {
namespace {

// LSD-SLAM's regularizeDepthMap as a plain loop over a snapshot of `valid`.
int ReferenceRegularize(const RegularizeOptions& o, bool remove_occlusions, DepthMap* depth) {
  DepthMap& dm = *depth;
  const std::vector<uint8_t> valid_in = dm.valid;
  const int w = dm.width, h = dm.height, r = o.radius;
  int dropped = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int i = dm.index(x, y);
      if (!valid_in[i]) continue;
      const float d = dm.idepth[i], var = dm.idepth_var[i];
      float sum_w = 0, sum_wd = 0;
      int validity_sum = 0, occluding = 0, not_occluding = 0;
      for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy) {
        for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
          const int j = dm.index(xx, yy);
          if (!valid_in[j]) continue;
          validity_sum += dm.validity[j];
          const float diff = dm.idepth[j] - d;
          const float var_n = dm.idepth_var[j];
          if (diff * diff > o.compatible_sigmas2 * (var + var_n)) {
            if (diff > 0) ++occluding;
            continue;
          }
          ++not_occluding;
          const float wn = 1.0f / var_n;
          sum_w += wn;
          sum_wd += wn * dm.idepth[j];
        }
      }
      const bool occluded = remove_occlusions && occluding > not_occluding;
      if (validity_sum < o.keep_min_validity_sum || occluded) {
        dm.valid[i] = 0;
        ++dropped;
        continue;
      }
      dm.idepth_smoothed[i] = sum_wd / sum_w;
    }
  }
  return dropped;
}

// LSD-SLAM's regularizeDepthMapFillHoles as a plain loop.
int ReferenceFillHoles(const ImageF& image, const RegularizeOptions& o, float min_gradient,
                       int blacklist_min, DepthMap* depth) {
  DepthMap& dm = *depth;
  const std::vector<uint8_t> valid_in = dm.valid;
  const int w = dm.width, h = dm.height, r = o.radius;
  int filled = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int i = dm.index(x, y);
      if (valid_in[i] || dm.blacklist[i] < blacklist_min) continue;
      if (!(GradientNorm2At(image, x, y) >= min_gradient * min_gradient)) continue;
      float sum_w = 0, sum_wd = 0;
      int validity_sum = 0;
      for (int yy = std::max(0, y - r); yy <= std::min(h - 1, y + r); ++yy) {
        for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx) {
          const int j = dm.index(xx, yy);
          if (!valid_in[j]) continue;
          validity_sum += dm.validity[j];
          const float wn = 1.0f / dm.idepth_var[j];
          sum_w += wn;
          sum_wd += wn * dm.idepth[j];
        }
      }
      if (validity_sum < o.fill_min_validity_sum || !(sum_w > 0)) continue;
      dm.valid[i] = 1;
      dm.idepth[i] = dm.idepth_smoothed[i] = sum_wd / sum_w;
      dm.idepth_var[i] = o.fill_var;
      dm.validity[i] = 0;
      ++filled;
    }
  }
  return filled;
}

// Two depth layers (so windows straddle occlusion edges), variances spanning compatible and
// incompatible neighbours, and a few NaN / infinite / non-positive values.
DepthMap RandomMap(int w, int h, double valid_fraction, std::mt19937* rng) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  DepthMap dm;
  dm.Reset(w, h);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int i = dm.index(x, y);
      const bool near_layer = (x / 5 + y / 4) % 2 == 0;
      dm.valid[i] = u(*rng) < valid_fraction;
      dm.idepth[i] = (near_layer ? 1.5f : 0.5f) + 0.05f * (u(*rng) - 0.5f);
      dm.idepth_var[i] = 1e-4f + 0.02f * u(*rng) * u(*rng);
      dm.idepth_smoothed[i] = -7.0f;  // untouched unless written
      dm.validity[i] = static_cast<uint8_t>(u(*rng) * 26.0f);
      dm.blacklist[i] = static_cast<int8_t>(-static_cast<int>(u(*rng) * 3.0f));
      const float special = u(*rng);
      if (special < 0.01f) {
        dm.idepth[i] = nan;
      } else if (special < 0.02f) {
        dm.idepth_var[i] = nan;
      } else if (special < 0.025f) {
        dm.idepth_var[i] = inf;
      } else if (special < 0.03f) {
        dm.idepth[i] = inf;
      } else if (special < 0.035f) {
        dm.idepth_var[i] = 0.0f;
      } else if (special < 0.04f) {
        dm.idepth_var[i] = -1e-3f;
      }
    }
  }
  return dm;
}

ImageF RandomImage(int w, int h, std::mt19937* rng) {
  std::uniform_real_distribution<float> u(0.0f, 30.0f);
  ImageF im(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) im(x, y) = (x * 7 + y * 3) % 11 == 0 ? NAN : u(*rng);
  }
  return im;
}

bool SameFloat(float a, float b) {
  if (std::isnan(a) && std::isnan(b)) return true;  // NaN payloads may differ
  uint32_t ua, ub;
  std::memcpy(&ua, &a, sizeof ua);
  std::memcpy(&ub, &b, sizeof ub);
  return ua == ub;
}

void ExpectSameMaps(const DepthMap& expected, const DepthMap& actual, const char* what) {
  ASSERT_EQ(expected.size(), actual.size());
  int mismatches = 0;
  for (size_t i = 0; i < expected.size(); ++i) {
    const bool same = expected.valid[i] == actual.valid[i] &&
                      expected.validity[i] == actual.validity[i] &&
                      SameFloat(expected.idepth[i], actual.idepth[i]) &&
                      SameFloat(expected.idepth_var[i], actual.idepth_var[i]) &&
                      SameFloat(expected.idepth_smoothed[i], actual.idepth_smoothed[i]);
    if (!same && ++mismatches <= 3) {
      ADD_FAILURE() << what << ": pixel " << i % expected.width << "," << i / expected.width
                    << " valid " << int(expected.valid[i]) << "/" << int(actual.valid[i])
                    << " smoothed " << expected.idepth_smoothed[i] << "/"
                    << actual.idepth_smoothed[i] << " idepth " << expected.idepth[i] << "/"
                    << actual.idepth[i];
    }
  }
  EXPECT_EQ(mismatches, 0) << what;
}

TEST(Regularize, BitIdenticalToThePlainLoop) {
  if (!RegularizeAvx2Available()) std::printf("no AVX2 here: the 4-lane kernel only\n");
  std::mt19937 rng(11);
  struct Size {
    int w, h;
  };
  // Wider and narrower than a lane block, not multiples of one, shorter than the window.
  const Size sizes[] = {{37, 23}, {64, 40}, {9, 5}, {3, 2}, {1, 7}, {83, 19}};
  int total_dropped = 0, total_filled = 0, total_occluded = 0, total_kept = 0;
  for (const Size& size : sizes) {
    for (const int radius : {1, 2, 5}) {
      for (const double valid_fraction : {0.25, 0.9}) {
        RegularizeOptions o;
        o.radius = radius;
        // Thresholds in the range of the random windows' validity sums.
        o.keep_min_validity_sum = radius == 1 ? 20 : 24;
        o.fill_min_validity_sum = radius == 1 ? 25 : 30;
        const DepthMap input = RandomMap(size.w, size.h, valid_fraction, &rng);
        const ImageF image = RandomImage(size.w, size.h, &rng);
        const float min_gradient = 5.0f;
        const int blacklist_min = -1;

        DepthMap ref_filled = input;
        const int n_filled = ReferenceFillHoles(image, o, min_gradient, blacklist_min, &ref_filled);
        DepthMap ref_plain = ref_filled, ref_occl = ref_filled;
        const int n_plain = ReferenceRegularize(o, false, &ref_plain);
        const int n_occl = ReferenceRegularize(o, true, &ref_occl);
        total_filled += n_filled;
        total_dropped += n_plain;
        total_occluded += n_occl - n_plain;
        for (size_t i = 0; i < ref_plain.size(); ++i) total_kept += ref_plain.valid[i];

        Frame frame;
        frame.pyramid.levels.push_back(image);
        for (const bool avx2 : {false, true}) {
          o.allow_avx2 = avx2;
          for (const int threads : {1, 2, 3}) {
            char what[160];
            std::snprintf(what, sizeof(what), "%dx%d r %d valid %.2f avx2 %d threads %d", size.w,
                          size.h, radius, valid_fraction, avx2, threads);
            DepthMap filled = input;
            EXPECT_EQ(FillHoles(frame, o, min_gradient, blacklist_min, threads, &filled), n_filled)
                << what;
            ExpectSameMaps(ref_filled, filled, what);
            DepthMap plain = ref_filled, occl = ref_filled;
            EXPECT_EQ(Regularize(o, false, threads, &plain), n_plain) << what;
            ExpectSameMaps(ref_plain, plain, what);
            EXPECT_EQ(Regularize(o, true, threads, &occl), n_occl) << what;
            ExpectSameMaps(ref_occl, occl, what);
          }
        }
      }
    }
  }
  // The maps exercise every outcome.
  std::printf("filled %d, dropped %d, dropped as occluded %d, kept %d\n", total_filled,
              total_dropped, total_occluded, total_kept);
  EXPECT_GT(total_filled, 100);
  EXPECT_GT(total_dropped, 100);
  EXPECT_GT(total_occluded, 100);
  EXPECT_GT(total_kept, 1000);
}

}  // namespace
}  // namespace rsslam::depth
