// Window points chosen in a rectified keyframe moved into the rows of its raw rolling-shutter
// image, where the window's points live (a host pixel and an inverse depth along its row
// camera's ray).
//
// The rectified image shows the scene from the keyframe's first-row camera: its pixel x at
// inverse depth ρ is the point X = K⁻¹ (x, 1)ᵀ / ρ, and the raw image shows X where the row
// camera of the velocity it was rectified with sees it, (R3) of map/keyframe_rows.h. The
// candidates are chosen in the rectified image and its depth (where the filter's estimates are)
// and only they are moved: a few per cell, of which the raw image's strongest gradient is kept,
// a few thousand fixed points instead of the whole map's.
#pragma once

#include <vector>

#include "rsslam/map/keyframe_rows.h"
#include "rsslam/window/select.h"

namespace rsslam::window {

// How many candidates per cell are moved (SelectCandidates' per_cell).
inline constexpr int kRawRowsCandidatesPerCell = 4;

// Each candidate at the raw pixel nearest to where `rows` sees its point, with the row camera's
// inverse depth and the variance scaled with it; of each cell's, the one where `raw_image`'s
// gradient is strongest. Those seen behind the camera or within kCandidateMargin of the border
// are left out. `rectified` comes grouped by cell, as SelectCandidates gives it. Without motion
// the candidates stay where they are.
std::vector<Candidate> InRawRows(const std::vector<Candidate>& rectified, const KeyframeRows& rows,
                                 const ImageF& raw_image);

}  // namespace rsslam::window
