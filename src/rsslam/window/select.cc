#include "rsslam/window/select.h"

#include <algorithm>
#include <cmath>

namespace rsslam::window {

WindowPoint MakePoint(const WindowFrame& host, int host_index, int u, int v, double idepth,
                      const WindowOptions& options) {
  WindowPoint p;
  p.host = host_index;
  p.u = u;
  p.v = v;
  p.idepth = p.idepth_prior = idepth;
  const double c2 = options.gradient_c * options.gradient_c;
  for (int q = 0; q < kPatternSize; ++q) {
    const Eigen::Vector3f s = host.image.Sample(u + kPattern[q][0], v + kPattern[q][1]);
    p.host_intensity[q] = s[0];
    p.gradient_weight[q] = static_cast<float>(c2 / (c2 + s[1] * s[1] + s[2] * s[2]));
  }
  return p;
}

namespace {

// Whether a valid estimate within 3 px of (x, y) differs from its inverse depth d by more than
// `ratio` × d.
bool NearDepthEdge(const DepthMap& depth, int x, int y, float d, double ratio) {
  constexpr int r = kPatternRadius + 1;
  for (int yy = std::max(0, y - r); yy <= std::min(depth.height - 1, y + r); ++yy) {
    for (int xx = std::max(0, x - r); xx <= std::min(depth.width - 1, x + r); ++xx) {
      const int j = depth.index(xx, yy);
      if (depth.valid[j] && std::abs(depth.idepth[j] - d) > ratio * d) return true;
    }
  }
  return false;
}

}  // namespace

std::vector<WindowPoint> SelectPoints(const WindowFrame& host, int host_index,
                                      const DepthMap& depth, int budget,
                                      const WindowOptions& options) {
  std::vector<WindowPoint> out;
  if (budget <= 0) return out;
  const int w = depth.width, h = depth.height;
  const int cell = std::max(4, static_cast<int>(std::sqrt(double(w) * h / budget)));
  const int margin = kPatternRadius + 2;
  for (int cy = margin; cy + cell <= h - margin; cy += cell) {
    for (int cx = margin; cx + cell <= w - margin; cx += cell) {
      int best = -1;
      double best_g2 = 0;
      for (int y = cy; y < cy + cell; ++y) {
        for (int x = cx; x < cx + cell; ++x) {
          const int i = depth.index(x, y);
          const float d = depth.idepth[i];
          if (!depth.valid[i] || !(d > 0) ||
              !(depth.idepth_var[i] <= options.max_relative_variance * d * d)) {
            continue;
          }
          const Eigen::Vector3f s = host.image.Sample(x, y);
          const double g2 = s[1] * s[1] + s[2] * s[2];
          if (g2 > best_g2 && !NearDepthEdge(depth, x, y, d, options.depth_edge_ratio)) {
            best_g2 = g2, best = i;
          }
        }
      }
      if (best < 0) continue;
      const int x = best % w, y = best / w;
      // Window units: lengths × scale, inverse depth ÷ scale, its variance ÷ scale².
      WindowPoint p = MakePoint(host, host_index, x, y, depth.idepth[best] / host.scale, options);
      const double var = depth.idepth_var[best] / (host.scale * host.scale);
      p.prior_weight = options.depth_prior_weight / std::max(var, 1e-12);
      out.push_back(p);
    }
  }
  // More cells than the budget (rounding): keep the strongest gradients.
  if (static_cast<int>(out.size()) > budget) out.resize(budget);
  return out;
}

}  // namespace rsslam::window
