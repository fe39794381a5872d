#include "rsslam/depth/regularize.h"

#include <algorithm>
#include <vector>

#include "rsslam/depth/gradient.h"
#include "rsslam/depth/parallel_rows.h"

namespace rsslam::depth {

namespace {
int SumCounts(const std::vector<int>& v) {
  int s = 0;
  for (int x : v) s += x;
  return s;
}
}  // namespace

int Regularize(const RegularizeOptions& o, bool remove_occlusions, int num_threads,
               DepthMap* depth) {
  DepthMap& dm = *depth;
  const std::vector<uint8_t> valid_in = dm.valid;
  const int w = dm.width, h = dm.height, r = o.radius;
  std::vector<int> dropped(std::max(1, num_threads), 0);
  ParallelRows(h, num_threads, [&](int t, int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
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
              if (diff > 0) ++occluding;  // a closer surface next to this pixel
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
          ++dropped[t];
          continue;
        }
        dm.idepth_smoothed[i] = sum_wd / sum_w;  // the centre itself is always compatible
      }
    }
  });
  return SumCounts(dropped);
}

int FillHoles(const Frame& kf_frame, const RegularizeOptions& o, float min_gradient,
              int blacklist_min, int num_threads, DepthMap* depth) {
  DepthMap& dm = *depth;
  const std::vector<uint8_t> valid_in = dm.valid;
  const int w = dm.width, h = dm.height, r = o.radius;
  const float min_g2 = min_gradient * min_gradient;
  std::vector<int> filled(std::max(1, num_threads), 0);
  ParallelRows(h, num_threads, [&](int t, int y0, int y1) {
    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < w; ++x) {
        const int i = dm.index(x, y);
        if (valid_in[i] || dm.blacklist[i] < blacklist_min) continue;
        if (!(GradientNorm2At(kf_frame.image(0), x, y) >= min_g2)) continue;  // NaN: no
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
        ++filled[t];
      }
    }
  });
  return SumCounts(filled);
}

}  // namespace rsslam::depth
