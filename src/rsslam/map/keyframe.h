// A keyframe: the frame it was made from, its semi-dense inverse-depth map and its Sim(3) pose
// S_w_kf (keyframe to world; the scale maps the keyframe's normalised depth units to world units).
// The frame needs no gradient images (Frame::Build(..., /*gradients=*/false)): the depth update
// computes the keyframe gradients it uses from the image.
#pragma once

#include <cstddef>

#include "rsslam/geometry/sim3.h"
#include "rsslam/map/depth_map.h"
#include "rsslam/map/frame.h"

namespace rsslam {

struct Keyframe {
  Frame frame;
  DepthMap depth;  // same size as frame.image(0)
  Sim3 S_w_kf;

  // Heap bytes of every buffer the keyframe holds (images, any gradients, the depth map).
  size_t MemoryBytes() const { return frame.MemoryBytes() + depth.MemoryBytes(); }
};

}  // namespace rsslam
