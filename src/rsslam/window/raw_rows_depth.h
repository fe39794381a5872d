// A rectified keyframe's depth estimates moved into the rows of its raw rolling-shutter image,
// where the window's points live (a host pixel and an inverse depth along its row camera's ray).
//
// The rectified image shows the scene from the keyframe's first-row camera: its pixel x at
// inverse depth ρ is the point X = K⁻¹ (x, 1)ᵀ / ρ, and the raw image shows X where the row
// camera of the velocity it was rectified with sees it, (R3) of map/keyframe_rows.h.
#pragma once

#include "rsslam/map/depth_map.h"
#include "rsslam/map/keyframe_rows.h"

namespace rsslam::window {

// The valid estimates of `rectified` at the raw pixel nearest to where `rows` sees each (the
// nearer surface where two land on one pixel), with the row camera's inverse depth and the
// variance scaled with it; the other fields are left empty. A keyframe without motion gives
// `rectified`'s estimates back unchanged.
DepthMap DepthInRawRows(const DepthMap& rectified, const KeyframeRows& rows);

}  // namespace rsslam::window
