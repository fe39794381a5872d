// The report's data (RSSLAM_REPORT in data.js) piece by piece, in the layout view.js reads:
// numbers rounded to what a screen can show, point clouds as base64 typed arrays (little-endian
// float32 positions, uint8 grey, uint16 keyframe) so a million numbers need no JSON parsing.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rsslam/eval/evaluate.h"
#include "rsslam/geometry/sim3.h"
#include "rsslam/geometry/trajectory.h"
#include "rsslam/io/ply.h"
#include "view_run.h"

namespace rsslam::app {

std::string Base64(const std::string& bytes);

// {"t": [...], "p": [x0, y0, z0, x1, ...], "q": [qx0, qy0, qz0, qw0, ...]}, each pose mapped by
// S: p ↦ S p, R ↦ R_S R (the pose of a camera in the aligned map).
nlohmann::json PosesJson(const Trajectory& T_w_c, const Sim3& S);

// Up to `budget` of the points, mapped by S, in a shuffled order fixed by `seed` (any prefix is a
// uniform sub-sample): {"in_file", "embedded", "xyz", "grey", "keyframe"} (keyframe null when the
// file has none).
nlohmann::json PointsJson(const std::vector<PlyPoint>& points, const Sim3& S, int64_t budget,
                          uint64_t seed);

// frames.csv for the time slider and the plots: {"t", "state" (0 tracked, 1 lost, 2 relocalised,
// 3 initialised, 4 unreadable, 5 other), "keyframe" (row in keyframes), "good", "pose" (index
// into the trajectory, -1 for a frame without pose)}.
nlohmann::json FramesJson(const ViewRun& run);

// ATE / RPE / Hedborg figures and the per-pair translation error over time.
nlohmann::json EvalJson(const eval::EvalResult& r);

// Pinhole intrinsics of the run (summary.json's options.camera), or null.
nlohmann::json CameraJson(const nlohmann::json& summary);

// The unit vector most cameras of these trajectories hold as "up" (minus their mean image-y
// axis, cameras being held upright); world z when that is undefined.
Vec3 UpDirection(const std::vector<Trajectory>& aligned);

}  // namespace rsslam::app
