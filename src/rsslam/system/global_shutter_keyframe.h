// A global-shutter twin of a raw rolling-shutter keyframe, for the Sim(3) alignment between
// keyframes (loop/constraints.h). The alignment projects one keyframe's points into the other
// keyframe's image with one pose; a raw keyframe's image has a pose per row. Its twin is the
// view of its first-row camera (the keyframe's own frame and units): the raw image rectified
// with the keyframe's velocity (eq. 3.5, each grid node's depth from the keyframe's depth at the
// same pixel), and the keyframe's depth moved from its row cameras into that camera
// (depth/propagate.h with map/keyframe_rows.h: each point from its row camera, R2, into the
// twin's pixel). The twin's Sim(3) pose is the keyframe's, so a constraint between twins is one
// between the keyframes. A keyframe without rolling-shutter motion is returned as it is.
#pragma once

#include "rsslam/camera/pinhole.h"
#include "rsslam/depth/options.h"
#include "rsslam/map/keyframe.h"
#include "rsslam/rs/depth_grid.h"
#include "rsslam/rs/rectifier.h"

namespace rsslam::system {

struct GlobalShutterTwinOptions {
  rs::RectifierOptions rectifier;  // its model is forced to rotation + translation
  rs::DepthGridOptions depth_grid;
  depth::PropagateOptions propagate;
  int invalid_margin_px = 2;  // no depth this close to the rectifier's border fill
  int num_levels = 5;         // pyramid levels of the twin's frame
};

Keyframe GlobalShutterTwin(const Keyframe& raw, const PinholeCamera& camera,
                           const GlobalShutterTwinOptions& options);

}  // namespace rsslam::system
