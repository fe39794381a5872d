// Keeping the rectified image's invalid pixels out of tracking and depth.
//
// A rectified pixel whose source lies outside the rolling-shutter image (RectifyImage's `valid`
// mask is 0 there) holds border fill, not scene: on fast motion that is a band tens of pixels
// wide along the image border (fast preset: up to 230°/s, 0.12 rad over a 30 ms readout ≈ 60 px
// at f = 500). A global-shutter camera would simply not see there. Tracking and depth treat any
// textured pixel as scene, so the band made keyframe points and stereo matches on stretched
// border content, and pulled the tracked pose. Instead of passing the mask into the tracker's and
// the depth update's inner loops, the frame is built so that those pixels carry no information:
//   - a tracked frame's gradient is zero there on every pyramid level (a margin wide, covering
//     the central differences and bilinear lookups that reach into the fill), and its intensity
//     is non-finite there for tracking, so a keyframe point that lands there is dropped as one
//     outside the image (it cannot pull the pose);
//   - a keyframe's depth (random initial or propagated) is dropped there, so its tracking
//     reference holds no point with fill intensity. Keyframes carry no gradient images (the
//     depth update computes the gradients it needs from the image), so later stereo updates
//     may still create estimates on the fill of a keyframe's own image.
#pragma once

#include <cstdint>
#include <vector>

#include "rsslam/map/depth_map.h"
#include "rsslam/map/frame.h"

namespace rsslam::rs {

// Per pyramid level l, 1 where a level-l pixel is at most `margin_px` level-l pixels away from
// one whose 2^l × 2^l footprint at level 0 contains an invalid level-0 pixel. `valid_level0` is
// RectifyImage's mask (width × height of level 0; empty: everything valid, nothing returned).
std::vector<std::vector<uint8_t>> InvalidMaskPyramid(const std::vector<uint8_t>& valid_level0,
                                                     int width, int height, int num_levels,
                                                     int margin_px);

// Zeroes the gradients of `frame` (all levels that have gradients) where the masks say invalid.
// No-op when `valid_level0` is empty.
void SuppressInvalidPixels(const std::vector<uint8_t>& valid_level0, int margin_px, Frame* frame);

// The frame tracking sees: a copy of `frame` whose intensity is non-finite (NaN) on every
// level-l pixel whose footprint holds an invalid level-0 pixel (no margin), so that the tracker
// drops a point whose bilinear lookup touches the fill, as it drops a point projected outside
// the image (a global-shutter camera would not see there). Call it on a frame whose gradients
// were suppressed (SuppressInvalidPixels), so that gradients stay finite. The mapping stage keeps
// the finite frame (stereo and keyframes need finite intensities).
Frame FrameForTracking(const Frame& frame, const std::vector<uint8_t>& valid_level0);

// Drops depth estimates (valid = 0) where the level-0 mask, grown by `margin_px`, is invalid.
// Returns the number dropped.
int DropInvalidDepth(const std::vector<uint8_t>& valid_level0, int margin_px, DepthMap* depth);

}  // namespace rsslam::rs
