// A keyframe: the frame it was made from, its semi-dense inverse-depth map and its Sim(3) pose
// S_w_kf (keyframe to world; the scale maps the keyframe's normalised depth units to world units).
// A keyframe made from a raw rolling-shutter frame also keeps the velocity it was tracked with
// (`rows`): its pixels and inverse depths are then those of their row cameras (keyframe_rows.h).
// The frame needs no gradient images (Frame::Build(..., /*gradients=*/false)): the depth update
// computes the keyframe gradients it uses from the image.
#pragma once

#include <cstddef>

#include "rsslam/geometry/sim3.h"
#include "rsslam/map/depth_map.h"
#include "rsslam/map/frame.h"
#include "rsslam/map/keyframe_rows.h"

namespace rsslam {

struct Keyframe {
  Frame frame;
  DepthMap depth;  // same size as frame.image(0)
  Sim3 S_w_kf;
  // Raw rolling-shutter keyframe: its readout and velocity (first-row camera, keyframe units).
  // Default (no motion): a global-shutter or rectified image, every row at the first row's pose.
  KeyframeRowMotion rows;

  // Heap bytes of every buffer the keyframe holds (images, any gradients, the depth map).
  size_t MemoryBytes() const { return frame.MemoryBytes() + depth.MemoryBytes(); }
};

}  // namespace rsslam
