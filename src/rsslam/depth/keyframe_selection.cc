#include "rsslam/depth/keyframe_selection.h"

namespace rsslam::depth {

float PointUsage(const DepthMap& depth, const PinholeCamera& camera, const SE3& T_f_kf) {
  const Eigen::Matrix3f R = T_f_kf.rotationMatrix().cast<float>();
  const Eigen::Vector3f t = T_f_kf.translation().cast<float>();
  const float fx = camera.fx, fy = camera.fy, cx = camera.cx, cy = camera.cy;
  int total = 0, visible = 0;
  for (int y = 0; y < depth.height; ++y) {
    for (int x = 0; x < depth.width; ++x) {
      const int i = depth.index(x, y);
      if (!depth.valid[i]) continue;
      ++total;
      // Scaled by the inverse depth: q = R ray + d t has the direction of the frame point.
      const Eigen::Vector3f q =
          R * Eigen::Vector3f((x - cx) / fx, (y - cy) / fy, 1.0f) + depth.idepth[i] * t;
      if (!(q.z() > 0)) continue;
      const float u = fx * q.x() / q.z() + cx, v = fy * q.y() / q.z() + cy;
      if (u >= 0 && v >= 0 && u <= camera.width - 1 && v <= camera.height - 1) ++visible;
    }
  }
  return total > 0 ? static_cast<float>(visible) / total : 0.0f;
}

float KeyframeScore(const SE3& T_f_kf, float mean_idepth, float usage,
                    const KeyframeSelectionOptions& o) {
  const float dist = static_cast<float>(T_f_kf.translation().norm()) * mean_idepth * o.dist_weight;
  const float unused = (1.0f - usage) * o.usage_weight;
  return dist * dist + unused * unused;
}

bool NeedNewKeyframe(const SE3& T_f_kf, float mean_idepth, float usage,
                     const KeyframeSelectionOptions& o) {
  return KeyframeScore(T_f_kf, mean_idepth, usage, o) > o.threshold;
}

bool TrackingCostRose(double final_cost, double first_final_cost,
                      const KeyframeSelectionOptions& o) {
  return o.cost_factor > 0 && final_cost > o.cost_factor * first_final_cost;
}

}  // namespace rsslam::depth
