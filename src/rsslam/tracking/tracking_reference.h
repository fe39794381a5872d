// The keyframe side of direct image alignment: per pyramid level, the semi-dense points with a
// usable inverse depth, stored as structure-of-arrays for the trackers' vectorised loops.
//
// A point's 3-D position is in keyframe coordinates and in the keyframe's scale (the DepthMap's):
// p = K_l⁻¹ (x, y, 1)ᵀ / idepth, or for a raw rolling-shutter keyframe (KeyframeRowMotion with
// a velocity) the point of its row camera, p = T_kf_row(τ_y) K_l⁻¹ (x, y, 1)ᵀ / idepth
// (map/keyframe_rows.h, R2), with the raw image's grey value and gradient. Levels follow
// ImagePyramid / PinholeCamera::AtLevel, and the inverse depth of level l > 0 is the
// variance-weighted average of level l − 1 (DownsampleDepth).
#pragma once

#include <cstddef>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/image/image.h"
#include "rsslam/map/depth_map.h"
#include "rsslam/map/keyframe.h"
#include "rsslam/tracking/aligned.h"
#include "rsslam/util/option_spec.h"

namespace rsslam {

struct TrackingReferenceLevel {
  PinholeCamera camera;  // this level's camera
  int num_points = 0;    // arrays below hold num_points entries (+ padding to kTrackingLanes)
  // Point in keyframe coordinates (z = 1 / idepth; for a raw keyframe's row camera the ray's
  // depth is 1 / idepth and z differs from it by the row camera's motion, which the trackers'
  // variance weight (eq. 2.16, ∂r/∂D with 1/D = z) neglects: millimetres over a readout).
  AlignedFloats x, y, z;
  AlignedFloats idepth;          // inverse depth
  AlignedFloats idepth_var;      // its variance
  AlignedFloats intensity;       // keyframe grey value at the point's pixel
  AlignedFloats grad_x, grad_y;  // keyframe image gradient there (grey levels per pixel)
};

class TrackingReference {
 public:
  struct Options {
    int num_levels = 5;  // pyramid levels (LSD-SLAM: PYRAMID_LEVELS = 5)
    // Track on the regularised inverse depth (DepthMap::idepth_smoothed), as LSD-SLAM does;
    // pixels whose smoothed value is not positive (or a map without one) fall back to idepth.
    bool use_smoothed_idepth = true;
    void Check() const;  // throws InputError
    template <class V>
    void Visit(V& v) {
      v(num_levels, Opt("num_levels", "Pyramid levels").Range(1, 8));
      v(use_smoothed_idepth, Opt("use_smoothed_idepth", "Track on the regularised depth"));
    }
  };

  // `image` is the keyframe's grey image, `depth` its inverse-depth map of the same size and
  // `camera` its (level-0) pinhole camera. Throws InputError on mismatched sizes or an
  // invalid camera, or when the coarsest level would be smaller than 4×4 pixels.
  // `rows`: the keyframe's rolling-shutter motion (default: global-shutter geometry).
  static TrackingReference Build(const ImageF& image, const DepthMap& depth,
                                 const PinholeCamera& camera, const Options& options,
                                 const KeyframeRowMotion& rows = {});
  static TrackingReference Build(const ImageF& image, const DepthMap& depth,
                                 const PinholeCamera& camera);
  // The same from the keyframe's image pyramid (ImagePyramid::Build of its image, at least
  // options.num_levels levels): a keyframe's frame already holds it, and its depth changes with
  // every update while the image does not.
  static TrackingReference Build(const ImagePyramid& images, const DepthMap& depth,
                                 const PinholeCamera& camera, const Options& options,
                                 const KeyframeRowMotion& rows = {});

  // The keyframe's image pyramid, depth map, camera and row motion.
  static TrackingReference Build(const Keyframe& keyframe, const Options& options);

  int num_levels() const { return static_cast<int>(levels_.size()); }
  const TrackingReferenceLevel& level(int l) const { return levels_.at(l); }
  const PinholeCamera& camera() const { return levels_.at(0).camera; }
  // Heap bytes held (all levels).
  size_t MemoryBytes() const;

 private:
  std::vector<TrackingReferenceLevel> levels_;
};

}  // namespace rsslam
