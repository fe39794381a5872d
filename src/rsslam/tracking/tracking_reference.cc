#include "rsslam/tracking/tracking_reference.h"

#include <string>

#include "rsslam/tracking/depth_pyramid.h"
#include "rsslam/util/error.h"

namespace rsslam {

void TrackingReference::Options::Check() const {
  if (num_levels < 1 || num_levels > 8) {
    throw InputError("", 0, "tracking reference: num_levels must be in [1, 8], got " +
                                std::to_string(num_levels));
  }
}

namespace {

void Pad(TrackingReferenceLevel* lv) {
  const size_t n = PadToLanes(lv->num_points);
  // Padding points sit at z = 1 on the optical axis with zero weightable content; the trackers
  // never read past num_points, the padding only keeps vector loads in bounds.
  for (AlignedFloats* a : {&lv->x, &lv->y, &lv->idepth_var, &lv->intensity, &lv->grad_x,
                           &lv->grad_y}) {
    a->resize(n, 0.0f);
  }
  lv->z.resize(n, 1.0f);
  lv->idepth.resize(n, 1.0f);
}

// The map with idepth replaced by idepth_smoothed where that is positive and finite.
DepthMap WithSmoothedIdepth(const DepthMap& in) {
  DepthMap out = in;
  if (in.idepth_smoothed.size() != in.idepth.size()) return out;
  for (size_t i = 0; i < in.idepth.size(); ++i) {
    const float d = in.idepth_smoothed[i];
    if (d > 0.0f && d < 1e30f) out.idepth[i] = d;
  }
  return out;
}

}  // namespace

TrackingReference TrackingReference::Build(const Keyframe& keyframe, const Options& options) {
  return Build(keyframe.frame.image(0), keyframe.depth, keyframe.frame.camera, options);
}

TrackingReference TrackingReference::Build(const ImageF& image, const DepthMap& depth,
                                           const PinholeCamera& camera, const Options& options) {
  options.Check();
  if (const std::string p = camera.Problem(); !p.empty()) {
    throw InputError("", 0, "tracking reference: camera: " + p);
  }
  if (image.width() != camera.width || image.height() != camera.height ||
      depth.width != camera.width || depth.height != camera.height ||
      depth.idepth.size() != static_cast<size_t>(depth.width) * depth.height ||
      depth.idepth_var.size() != depth.idepth.size() || depth.valid.size() != depth.idepth.size()) {
    throw InputError("", 0,
                     "tracking reference: image, depth map and camera must have the same size "
                     "(image " + std::to_string(image.width()) + "x" +
                         std::to_string(image.height()) + ", depth " +
                         std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                         ", camera " + std::to_string(camera.width) + "x" +
                         std::to_string(camera.height) + ")");
  }
  if ((camera.width >> (options.num_levels - 1)) < 4 ||
      (camera.height >> (options.num_levels - 1)) < 4) {
    throw InputError("", 0, "tracking reference: image too small for " +
                                std::to_string(options.num_levels) + " pyramid levels");
  }

  const ImagePyramid images = ImagePyramid::Build(image, options.num_levels);
  const DepthPyramid depths =
      DepthPyramid::Build(options.use_smoothed_idepth ? WithSmoothedIdepth(depth) : depth,
                          options.num_levels);
  TrackingReference ref;
  ref.levels_.resize(options.num_levels);
  for (int l = 0; l < options.num_levels; ++l) {
    TrackingReferenceLevel& lv = ref.levels_[l];
    lv.camera = camera.AtLevel(l);
    const ImageF& img = images.levels[l];
    const DepthMap& dm = depths.levels[l];
    ImageF gx, gy;
    Gradients(img, &gx, &gy);
    const float ifx = static_cast<float>(1.0 / lv.camera.fx);
    const float ify = static_cast<float>(1.0 / lv.camera.fy);
    const float cx = static_cast<float>(lv.camera.cx), cy = static_cast<float>(lv.camera.cy);
    int count = 0;
    for (int i = 0; i < dm.width * dm.height; ++i) count += UsableIdepth(dm, i) ? 1 : 0;
    for (AlignedFloats* a : {&lv.x, &lv.y, &lv.z, &lv.idepth, &lv.idepth_var, &lv.intensity,
                             &lv.grad_x, &lv.grad_y}) {
      a->reserve(PadToLanes(count));
    }
    for (int y = 0; y < dm.height; ++y) {
      for (int x = 0; x < dm.width; ++x) {
        const int i = dm.index(x, y);
        if (!UsableIdepth(dm, i)) continue;
        const float d = dm.idepth[i];
        const float z = 1.0f / d;
        lv.x.push_back((x - cx) * ifx * z);
        lv.y.push_back((y - cy) * ify * z);
        lv.z.push_back(z);
        lv.idepth.push_back(d);
        lv.idepth_var.push_back(dm.idepth_var[i]);
        lv.intensity.push_back(img(x, y));
        lv.grad_x.push_back(gx(x, y));
        lv.grad_y.push_back(gy(x, y));
      }
    }
    lv.num_points = count;
    Pad(&lv);
  }
  return ref;
}

TrackingReference TrackingReference::Build(const ImageF& image, const DepthMap& depth,
                                           const PinholeCamera& camera) {
  return Build(image, depth, camera, Options());
}

size_t TrackingReference::MemoryBytes() const {
  size_t bytes = levels_.capacity() * sizeof(TrackingReferenceLevel);
  for (const TrackingReferenceLevel& lv : levels_) {
    for (const AlignedFloats* a : {&lv.x, &lv.y, &lv.z, &lv.idepth, &lv.idepth_var,
                                   &lv.intensity, &lv.grad_x, &lv.grad_y}) {
      bytes += a->capacity() * sizeof(float);
    }
  }
  return bytes;
}

}  // namespace rsslam
