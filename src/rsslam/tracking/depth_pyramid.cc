#include "rsslam/tracking/depth_pyramid.h"

#include "rsslam/util/error.h"

namespace rsslam {

DepthMap DownsampleDepth(const DepthMap& in) {
  DepthMap out;
  out.Reset(in.width / 2, in.height / 2);
  for (int y = 0; y < out.height; ++y) {
    for (int x = 0; x < out.width; ++x) {
      double sum_w = 0.0, sum_wd = 0.0;
      for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) {
          const int i = in.index(2 * x + dx, 2 * y + dy);
          if (!UsableIdepth(in, i)) continue;
          const double w = 1.0 / in.idepth_var[i];
          sum_w += w;
          sum_wd += w * in.idepth[i];
        }
      }
      if (sum_w > 0.0) {
        const int o = out.index(x, y);
        out.idepth[o] = static_cast<float>(sum_wd / sum_w);
        out.idepth_var[o] = static_cast<float>(1.0 / sum_w);
        out.valid[o] = 1;
      }
    }
  }
  return out;
}

DepthPyramid DepthPyramid::Build(const DepthMap& level0, int num_levels) {
  RSSLAM_CHECK(num_levels >= 1);
  RSSLAM_CHECK(level0.idepth.size() == static_cast<size_t>(level0.width) * level0.height);
  DepthPyramid p;
  p.levels.reserve(num_levels);
  p.levels.push_back(level0);
  for (int l = 1; l < num_levels; ++l) p.levels.push_back(DownsampleDepth(p.levels.back()));
  return p;
}

}  // namespace rsslam
