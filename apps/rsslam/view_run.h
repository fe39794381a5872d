// What `rsslam view` reads from one run folder of `rsslam run` (DESIGN.md §6): the trajectory,
// the keyframes, the point cloud, frames.csv, summary.json and the rolling-shutter frame pair
// (rs_frame_keeper.h). trajectory.txt is required; every other file may be missing (a run cut
// short, an older run) and is then empty here. Bad files are InputErrors with file and line.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rsslam/geometry/trajectory.h"
#include "rsslam/io/ply.h"

namespace rsslam::app {

// One row of frames.csv (the columns the report shows).
struct ViewFrame {
  int64_t index = 0;
  double t_s = 0.0;
  std::string state;  // tracked | lost | relocalised | initialised
  int keyframe_id = -1;
  bool new_keyframe = false;
  double good_fraction = 0.0;
};

struct ViewRun {
  std::string name;  // label in the report
  std::string dir;
  Trajectory trajectory;  // T_w_c of every tracked frame (trajectory.txt)
  Trajectory keyframes;   // keyframes.txt, in the order the point cloud's `keyframe` refers to
  std::vector<ViewFrame> frames;
  std::vector<PlyPoint> points;
  nlohmann::json summary;          // summary.json, or null
  nlohmann::json rs_frame;         // rs_frame.json, or null (then no PNG pair either)
  std::vector<std::string> notes;  // what was missing, for the report and the console
};

ViewRun ReadViewRun(const std::string& dir, const std::string& name);

// frames.csv as `rsslam run` writes it; InputError "file:line: ..." on a bad header or row.
std::vector<ViewFrame> ReadFramesCsv(const std::string& path);

// For each frame, the position in `run.keyframes` of the keyframe it was tracked against, -1
// when unknown. frames.csv names keyframes by id, and ids restart after a reinitialisation: the
// id is resolved through the time of the frame that made the keyframe.
std::vector<int> KeyframeRowOfFrames(const ViewRun& run);

}  // namespace rsslam::app
