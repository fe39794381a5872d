// The window's refined points as a correction of a keyframe's whole semi-dense depth. The depth
// filter's errors are smooth over the image (a wrong baseline or rotation during its stereo
// updates scales and tilts whole regions), so a few hundred good points, interpolated, correct
// most of the map, where the same points written into their own pixels would correct little
// (the oracle measurements: docs/experiments.md, "Global shutter: which depth the tracking
// needs"). So the window's points correct the map the frames are tracked against.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "rsslam/map/depth_map.h"

namespace rsslam::window {

// A refined inverse depth at a level-0 pixel of the keyframe, in the keyframe's units.
struct DepthSample {
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double idepth = 0;
};

struct DepthCorrectionReport {
  int samples = 0;       // the samples given
  int used = 0;          // on an estimate of the map and within max_log_change of the median
  double median = 0;     // the used samples' median log correction, taken out (the scale stays)
  double spread = 0;     // median |log correction − median| of the used samples
  bool applied = false;  // enough samples were used (min_samples_per_px)
};

// Each used sample's log correction e = ln(ρ_sample / ρ_map) at its nearest pixel; per cell of
// a grid with about `samples_per_cell` used samples per cell, their median; cells without one
// take their neighbours' mean, outwards; every estimate then scaled by exp of the field
// interpolated bilinearly between the cells' centres, less the overall median (the scale the
// pose graph knows the keyframe in stays). Samples whose correction is farther than
// `max_log_change` from the median are another surface (an occlusion) and are not used.
// Variances scale with the square. Fewer used samples than `min_samples_per_px` × the map's
// pixels (200 at 640×480) change nothing: a field over the whole image from a few dozen is an
// extrapolation (docs/window.md, "The depth the tracking reads", has what it did on real data).
DepthCorrectionReport CorrectDepth(const std::vector<DepthSample>& samples, DepthMap* depth,
                                   int samples_per_cell = 4, double max_log_change = 0.3,
                                   double min_samples_per_px = 200.0 / (640 * 480));

}  // namespace rsslam::window
