// A camera frame as the algorithms see it: id, time of the first row's exposure, the pinhole
// camera, the image pyramid with per-level gradients, and the current pose estimate T_w_c.
// Data only: tracking/ and depth/ read it; Build() just fills the pyramid. (io/'s DatasetFrame is
// the decoded input image a dataset yields; this is what the algorithms make of it.)
#pragma once

#include <cstddef>
#include <vector>

#include "rsslam/camera/pinhole.h"
#include "rsslam/geometry/se3.h"
#include "rsslam/image/image.h"

namespace rsslam {

struct Frame {
  int id = -1;
  double timestamp_s = 0.0;    // first-row exposure time (DESIGN.md §4)
  PinholeCamera camera;        // of level 0; level l is camera.AtLevel(l)
  ImagePyramid pyramid;        // level 0 = the (rectified) input image
  std::vector<ImageF> gx, gy;  // central-difference gradients of each level (empty: not built)
  SE3 T_w_c;                   // pose estimate (camera to world)

  // Builds the pyramid (num_levels ≥ 1) and, with `gradients`, its gradient images. The image must
  // match the camera's size. A keyframe needs none (depth/ computes the few it uses where needed):
  // without them it holds 2.5 MB less at 640 × 480.
  static Frame Build(int id, double timestamp_s, const ImageF& image, const PinholeCamera& camera,
                     int num_levels, bool gradients = true);

  int num_levels() const { return static_cast<int>(pyramid.levels.size()); }
  const ImageF& image(int level = 0) const { return pyramid.levels[level]; }

  // Heap bytes of the images (pyramid and gradients).
  size_t MemoryBytes() const;
  // Frees the gradient images (e.g. of an old keyframe that is no longer mapped or tracked on).
  void ReleaseGradients() {
    std::vector<ImageF>().swap(gx);
    std::vector<ImageF>().swap(gy);
  }
};

}  // namespace rsslam
