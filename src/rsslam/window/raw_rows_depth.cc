#include "rsslam/window/raw_rows_depth.h"

#include <cmath>

namespace rsslam::window {

DepthMap DepthInRawRows(const DepthMap& rectified, const KeyframeRows& rows) {
  DepthMap raw;
  raw.Reset(rectified.width, rectified.height);
  const PinholeCamera& camera = rows.camera();
  for (int y = 0; y < rectified.height; ++y) {
    for (int x = 0; x < rectified.width; ++x) {
      const int i = rectified.index(x, y);
      const float rho = rectified.idepth[i];
      if (!rectified.valid[i] || !(rho > 0)) continue;
      const Vec3 X((x - camera.cx) / camera.fx / rho, (y - camera.cy) / camera.fy / rho, 1 / rho);
      const KeyframeRows::Projection p = rows.Project(X);
      if (!p.in_front) continue;
      const int u = static_cast<int>(std::lround(p.u)), v = static_cast<int>(std::lround(p.v));
      if (u < 0 || v < 0 || u >= raw.width || v >= raw.height) continue;
      const int j = raw.index(u, v);
      if (raw.valid[j] && raw.idepth[j] >= p.idepth) continue;  // the nearer one occludes
      const double ratio = p.idepth / rho;
      raw.idepth[j] = static_cast<float>(p.idepth);
      raw.idepth_var[j] = static_cast<float>(rectified.idepth_var[i] * ratio * ratio);
      raw.valid[j] = 1;
    }
  }
  return raw;
}

}  // namespace rsslam::window
