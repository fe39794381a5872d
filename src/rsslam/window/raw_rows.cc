#include "rsslam/window/raw_rows.h"

#include <cmath>

#include "rsslam/image/gradient.h"

namespace rsslam::window {

std::vector<Candidate> InRawRows(const std::vector<Candidate>& rectified, const KeyframeRows& rows,
                                 const ImageF& raw_image) {
  const PinholeCamera& camera = rows.camera();
  const int margin = kCandidateMargin;
  std::vector<Candidate> raw;
  double best_g2 = 0;  // of the last cell's candidate in `raw`
  for (const Candidate& c : rectified) {
    const double rho = c.idepth;
    const Vec3 X((c.x - camera.cx) / camera.fx / rho, (c.y - camera.cy) / camera.fy / rho, 1 / rho);
    const KeyframeRows::Projection p = rows.Project(X);
    if (!p.in_front) continue;
    const int u = static_cast<int>(std::lround(p.u)), v = static_cast<int>(std::lround(p.v));
    if (u < margin || v < margin || u >= camera.width - margin || v >= camera.height - margin) {
      continue;
    }
    const double g2 = GradientNorm2At(raw_image, u, v);
    const bool same_cell = !raw.empty() && raw.back().cell == c.cell;
    if (same_cell && g2 <= best_g2) continue;
    if (!same_cell) raw.emplace_back();
    const double ratio = p.idepth / rho;
    raw.back() = {u, v, static_cast<float>(p.idepth),
                  static_cast<float>(c.idepth_var * ratio * ratio), c.cell};
    best_g2 = g2;
  }
  return raw;
}

}  // namespace rsslam::window
