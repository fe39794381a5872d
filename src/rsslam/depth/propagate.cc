#include "rsslam/depth/propagate.h"

#include <cmath>

#include "rsslam/depth/gradient.h"
#include "rsslam/depth/regularize.h"

namespace rsslam::depth {

PropagateStats PropagateDepth(const Keyframe& old_kf, const SE3& T_new_old,
                              const PropagateOptions& o, Keyframe* new_kf) {
  const DepthMap& src = old_kf.depth;
  const ImageF& old_image = old_kf.frame.image(0);
  const ImageF& new_image = new_kf->frame.image(0);
  const PinholeCamera& cam = new_kf->frame.camera;
  RSSLAM_CHECK(new_image.SameSize(old_image) && src.width == old_image.width() &&
               new_kf->frame.num_levels() > 0);
  DepthMap& dst = new_kf->depth;
  dst.Reset(src.width, src.height);
  const Eigen::Matrix3f R = T_new_old.rotationMatrix().cast<float>();
  const Eigen::Vector3f t = T_new_old.translation().cast<float>();
  const float fx = cam.fx, fy = cam.fy, cx = cam.cx, cy = cam.cy;
  // Raw rolling-shutter keyframes (map/keyframe_rows.h): each pixel has its row's camera.
  const KeyframeRows old_rows(old_kf.rows, old_kf.frame.camera, old_kf.frame.camera);
  const KeyframeRows new_rows(new_kf->rows, cam, cam);
  using RowProjection = KeyframeRows::Projection;
  const bool raw = old_rows.moving() || new_rows.moving();
  PropagateStats st;
  // Sequential on purpose: collisions make the result depend on visiting order, which is fixed.
  for (int y = 0; y < src.height; ++y) {
    for (int x = 0; x < src.width; ++x) {
      const int i = src.index(x, y);
      if (!src.valid[i]) continue;
      const float d0 = src.idepth[i];
      float d1, u, v;
      if (raw) {
        // The old pixel's point from its row camera (R2), seen by the new keyframe's row camera
        // of the row it lands in (R3); d1 along that camera's ray.
        const RowProjection p = new_rows.Project(T_new_old * old_rows.BackProject(x, y, d0));
        if (!p.in_front) continue;
        d1 = static_cast<float>(p.idepth);
        u = static_cast<float>(p.u);
        v = static_cast<float>(p.v);
      } else {
        const Eigen::Vector3f ray((x - cx) / fx, (y - cy) / fy, 1.0f);
        // p_new / z_old = R ray + d0 t, so d1 = d0 / z-component.
        const Eigen::Vector3f q = R * ray + d0 * t;
        if (!(q.z() > 0)) continue;
        d1 = d0 / q.z();
        u = fx * q.x() / q.z() + cx;
        v = fy * q.y() / q.z() + cy;
      }
      const int xn = static_cast<int>(std::lround(u)), yn = static_cast<int>(std::lround(v));
      if (xn < 0 || yn < 0 || xn >= dst.width || yn >= dst.height) continue;
      ++st.propagated;
      // Photometric consistency: an occluded or moved surface changes its colour.
      const float diff_c = old_image(x, y) - new_image(xn, yn);
      // (Written so that an invalid, NaN, pixel in either image is rejected too.)
      if (!(diff_c * diff_c <=
            o.max_color_diff2 + o.max_color_diff2_grad * GradientNorm2At(new_image, xn, yn))) {
        ++st.colour_rejected;
        continue;
      }
      const float ratio = d1 / d0;
      const float ratio2 = ratio * ratio;
      const float var1 = ratio2 * ratio2 * src.idepth_var[i] + o.var_prediction;
      const int j = dst.index(xn, yn);
      if (dst.valid[j]) {
        const float diff = dst.idepth[j] - d1;
        if (diff * diff > o.occlusion_sigmas2 * (var1 + dst.idepth_var[j])) {
          ++st.occluded;
          if (d1 < dst.idepth[j]) continue;  // the new one is behind: occluded
          dst.valid[j] = 0;                  // the old one is behind: replace it below
        } else {
          const float w = var1 / (var1 + dst.idepth_var[j]);
          dst.idepth[j] = w * dst.idepth[j] + (1 - w) * d1;
          dst.idepth_var[j] = var1 * dst.idepth_var[j] / (var1 + dst.idepth_var[j]);
          dst.idepth_smoothed[j] = dst.idepth[j];
          dst.validity[j] = static_cast<uint8_t>(std::min(255, dst.validity[j] + src.validity[i]));
          ++st.merged;
          continue;
        }
      }
      dst.valid[j] = 1;
      dst.idepth[j] = dst.idepth_smoothed[j] = d1;
      dst.idepth_var[j] = var1;
      dst.validity[j] = src.validity[i];
    }
  }
  return st;
}

float NormaliseMeanIdepth(DepthMap* depth) {
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < depth->size(); ++i) {
    if (depth->valid[i]) {
      sum += depth->idepth_smoothed[i];
      ++n;
    }
  }
  if (n == 0 || !(sum > 0)) return 1.0f;
  const float s = static_cast<float>(n / sum);
  for (size_t i = 0; i < depth->size(); ++i) {
    depth->idepth[i] *= s;
    depth->idepth_smoothed[i] *= s;
    depth->idepth_var[i] *= s * s;
  }
  return s;
}

Sim3 ApplyIdepthScale(const Sim3& S_w_kf, float idepth_scale) {
  return S_w_kf * Sim3(SO3(), static_cast<double>(idepth_scale), Vec3::Zero());
}

float MakeKeyframeDepth(const Keyframe& old_kf, const SE3& T_new_old, const DepthOptions& options,
                        Keyframe* new_kf, PropagateStats* stats) {
  const PropagateStats st = PropagateDepth(old_kf, T_new_old, options.propagate, new_kf);
  if (stats) *stats = st;
  if (options.regularize.fill_holes) {
    FillHoles(new_kf->frame, options.regularize, options.stereo.min_gradient,
              options.fusion.blacklist_min, options.num_threads, &new_kf->depth);
  }
  Regularize(options.regularize, /*remove_occlusions=*/true, options.num_threads, &new_kf->depth);
  const float s = NormaliseMeanIdepth(&new_kf->depth);
  new_kf->rows.velocity.head<3>() /= s;  // lengths in the new units: old ones / s
  return s;
}

}  // namespace rsslam::depth
