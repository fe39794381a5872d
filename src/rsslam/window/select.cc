#include "rsslam/window/select.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "rsslam/image/gradient.h"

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

std::vector<Candidate> SelectCandidates(const ImageF& image, const DepthMap& depth,
                                        int budget, const WindowOptions& options, int per_cell) {
  std::vector<Candidate> out;
  if (budget <= 0 || per_cell <= 0) return out;
  const int w = depth.width, h = depth.height;
  const int cell = std::max(4, static_cast<int>(std::sqrt(double(w) * h / budget)));
  const int margin = kCandidateMargin;
  std::vector<std::pair<double, int>> best;  // (gradient², pixel) of the cell, strongest first
  int cells_with_one = 0;
  for (int cy = margin; cy + cell <= h - margin; cy += cell) {
    for (int cx = margin; cx + cell <= w - margin; cx += cell) {
      best.clear();
      for (int y = cy; y < cy + cell; ++y) {
        for (int x = cx; x < cx + cell; ++x) {
          const int i = depth.index(x, y);
          const float d = depth.idepth[i];
          if (!depth.valid[i] || !(d > 0) ||
              !(depth.idepth_var[i] <= options.max_relative_variance * d * d)) {
            continue;
          }
          const double g2 = GradientNorm2At(image, x, y);
          const bool places = static_cast<int>(best.size()) < per_cell || g2 > best.back().first;
          if (g2 > 0 && places && !NearDepthEdge(depth, x, y, d, options.depth_edge_ratio)) {
            if (static_cast<int>(best.size()) == per_cell) best.pop_back();
            auto at = std::find_if(best.begin(), best.end(), [&](auto& b) { return g2 > b.first; });
            best.insert(at, {g2, i});
          }
        }
      }
      if (best.empty()) continue;
      // More cells than the budget (rounding): the first ones.
      if (++cells_with_one > budget) return out;
      for (const auto& [g2, i] : best) {
        out.push_back({i % w, i / w, depth.idepth[i], depth.idepth_var[i], cells_with_one - 1});
      }
    }
  }
  return out;
}

WindowPoint PointOf(const WindowFrame& host, int host_index, const Candidate& c,
                    const WindowOptions& options) {
  // Window units: lengths × scale, inverse depth ÷ scale, its variance ÷ scale².
  WindowPoint p = MakePoint(host, host_index, c.x, c.y, c.idepth / host.scale, options);
  const double var = c.idepth_var / (host.scale * host.scale);
  p.prior_weight = options.depth_prior_weight / std::max(var, 1e-12);
  return p;
}

}  // namespace rsslam::window
