#include "rsslam/depth/propagate.h"

#include <algorithm>
#include <cmath>

#include "rsslam/depth/regularize.h"
#include "rsslam/image/gradient.h"

namespace rsslam::depth {

namespace {

// Where an old keyframe's estimate lands in the new keyframe: pixel (u, v), inverse depth d1.
struct Landing {
  float d1, u, v;
};

// The forward warp of an old-keyframe pixel: pinhole, or through each pixel's row camera for raw
// rolling-shutter keyframes (map/keyframe_rows.h).
class ForwardWarp {
 public:
  ForwardWarp(const Keyframe& old_kf, const SE3& T_new_old, const Keyframe& new_kf)
      : R_(T_new_old.rotationMatrix().cast<float>()),
        t_(T_new_old.translation().cast<float>()),
        fx_(new_kf.frame.camera.fx),
        fy_(new_kf.frame.camera.fy),
        cx_(new_kf.frame.camera.cx),
        cy_(new_kf.frame.camera.cy),
        T_new_old_(T_new_old),
        old_rows_(old_kf.rows, old_kf.frame.camera, old_kf.frame.camera),
        new_rows_(new_kf.rows, new_kf.frame.camera, new_kf.frame.camera),
        raw_(old_rows_.moving() || new_rows_.moving()) {}

  // False when the point is not in front of the new camera.
  bool Land(int x, int y, float d0, Landing* l) const {
    if (raw_) {
      // The old pixel's point from its row camera (R2), seen by the new keyframe's row camera
      // of the row it lands in (R3); d1 along that camera's ray.
      const KeyframeRows::Projection p =
          new_rows_.Project(T_new_old_ * old_rows_.BackProject(x, y, d0));
      if (!p.in_front) return false;
      l->d1 = static_cast<float>(p.idepth);
      l->u = static_cast<float>(p.u);
      l->v = static_cast<float>(p.v);
      return true;
    }
    const Eigen::Vector3f ray((x - cx_) / fx_, (y - cy_) / fy_, 1.0f);
    // p_new / z_old = R ray + d0 t, so d1 = d0 / z-component.
    const Eigen::Vector3f q = R_ * ray + d0 * t_;
    if (!(q.z() > 0)) return false;
    l->d1 = d0 / q.z();
    l->u = fx_ * q.x() / q.z() + cx_;
    l->v = fy_ * q.y() / q.z() + cy_;
    return true;
  }

 private:
  const Eigen::Matrix3f R_;
  const Eigen::Vector3f t_;
  const float fx_, fy_, cx_, cy_;
  const SE3& T_new_old_;
  const KeyframeRows old_rows_, new_rows_;
  const bool raw_;
};

// Writes the estimate (d1, var1) into dst at j; a collision keeps the closer of two
// incompatible estimates and fuses compatible ones (inverse-variance weights).
void Deposit(float d1, float var1, uint8_t validity, int j, const PropagateOptions& o,
             DepthMap* dst_map, PropagateStats* st) {
  DepthMap& dst = *dst_map;
  if (dst.valid[j]) {
    const float diff = dst.idepth[j] - d1;
    if (diff * diff > o.occlusion_sigmas2 * (var1 + dst.idepth_var[j])) {
      ++st->occluded;
      if (d1 < dst.idepth[j]) return;  // the new one is behind: occluded
      dst.valid[j] = 0;                // the old one is behind: replace it below
    } else {
      const float w = var1 / (var1 + dst.idepth_var[j]);
      dst.idepth[j] = w * dst.idepth[j] + (1 - w) * d1;
      dst.idepth_var[j] = var1 * dst.idepth_var[j] / (var1 + dst.idepth_var[j]);
      dst.idepth_smoothed[j] = dst.idepth[j];
      dst.validity[j] = static_cast<uint8_t>(std::min(255, dst.validity[j] + validity));
      ++st->merged;
      return;
    }
  }
  dst.valid[j] = 1;
  dst.idepth[j] = dst.idepth_smoothed[j] = d1;
  dst.idepth_var[j] = var1;
  dst.validity[j] = validity;
}

}  // namespace

PropagateStats PropagateDepth(const Keyframe& old_kf, const SE3& T_new_old,
                              const PropagateOptions& o, Keyframe* new_kf) {
  const DepthMap& src = old_kf.depth;
  const ImageF& old_image = old_kf.frame.image(0);
  const ImageF& new_image = new_kf->frame.image(0);
  RSSLAM_CHECK(new_image.SameSize(old_image) && src.width == old_image.width() &&
               new_kf->frame.num_levels() > 0);
  DepthMap& dst = new_kf->depth;
  dst.Reset(src.width, src.height);
  const ForwardWarp warp(old_kf, T_new_old, *new_kf);
  PropagateStats st;
  // Sequential on purpose: collisions make the result depend on visiting order, which is fixed.
  for (int y = 0; y < src.height; ++y) {
    for (int x = 0; x < src.width; ++x) {
      const int i = src.index(x, y);
      if (!src.valid[i]) continue;
      const float d0 = src.idepth[i];
      Landing l{};
      if (!warp.Land(x, y, d0, &l)) continue;
      const int xn = static_cast<int>(std::lround(l.u)), yn = static_cast<int>(std::lround(l.v));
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
      const float ratio = l.d1 / d0;
      const float ratio2 = ratio * ratio;
      const float var1 = ratio2 * ratio2 * src.idepth_var[i] + o.var_prediction;
      Deposit(l.d1, var1, src.validity[i], dst.index(xn, yn), o, &dst, &st);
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
