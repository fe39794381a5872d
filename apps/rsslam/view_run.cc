#include "view_run.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "rsslam/io/trajectory_io.h"
#include "rsslam/util/error.h"
#include "rsslam/util/text.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> SplitCommas(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string field; std::getline(s, field, ',');) out.push_back(Trim(field));
  return out;
}

bool HasPoses(const std::string& path) {
  for (const std::string& line : ReadLines(path)) {
    const std::string t = Trim(line);
    if (!t.empty() && t[0] != '#') return true;
  }
  return false;
}

// A TUM file that may be missing or hold no pose (every frame lost).
Trajectory ReadPosesIfAny(const std::string& path, std::vector<std::string>* notes) {
  if (!fs::exists(path)) {
    notes->push_back(path + ": missing");
    return {};
  }
  if (!HasPoses(path)) {
    notes->push_back(path + ": no pose");
    return {};
  }
  TrajectoryFile f = ReadTumTrajectory(path);
  for (const std::string& w : f.warnings) notes->push_back(w);
  return f.poses;
}

nlohmann::json ReadJsonIfAny(const std::string& path, std::vector<std::string>* notes) {
  if (!fs::exists(path)) {
    notes->push_back(path + ": missing");
    return nullptr;
  }
  std::ifstream in(path);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, std::string("expected JSON: ") + e.what());
  }
}

}  // namespace

std::vector<ViewFrame> ReadFramesCsv(const std::string& path) {
  const std::vector<std::string> lines = ReadLines(path);
  if (lines.empty() || SplitCommas(lines[0]).size() < 6 || SplitCommas(lines[0])[0] != "index") {
    throw InputError(path, 1, "expected the header of rsslam's frames.csv (index,t_s,state,...)");
  }
  std::vector<ViewFrame> frames;
  for (size_t i = 1; i < lines.size(); ++i) {
    const int line = static_cast<int>(i) + 1;
    if (Trim(lines[i]).empty()) continue;
    const std::vector<std::string> f = SplitCommas(lines[i]);
    if (f.size() < 6) {
      throw InputError(
          path, line,
          "expected at least 6 comma-separated fields, found " + std::to_string(f.size()));
    }
    ViewFrame v;
    v.index = ParseInteger(f[0], path, line, "index");
    v.t_s = ParseFiniteDouble(f[1], path, line, "t_s");
    v.state = f[2];
    v.keyframe_id = static_cast<int>(ParseInteger(f[3], path, line, "keyframe_id"));
    v.new_keyframe = ParseInteger(f[4], path, line, "new_keyframe") != 0;
    v.good_fraction = ParseFiniteDouble(f[5], path, line, "good_fraction");
    frames.push_back(v);
  }
  return frames;
}

ViewRun ReadViewRun(const std::string& dir, const std::string& name) {
  const fs::path d(dir);
  if (!fs::is_directory(d)) throw InputError(dir, 0, "expected a run folder of rsslam run");
  const std::string traj = (d / "trajectory.txt").string();
  if (!fs::exists(traj)) throw InputError(traj, 0, "missing: not a run folder of rsslam run?");
  ViewRun run;
  run.name = name;
  run.dir = dir;
  run.trajectory = ReadPosesIfAny(traj, &run.notes);
  run.keyframes = ReadPosesIfAny((d / "keyframes.txt").string(), &run.notes);
  const std::string frames = (d / "frames.csv").string();
  if (fs::exists(frames)) {
    run.frames = ReadFramesCsv(frames);
  } else {
    run.notes.push_back(frames + ": missing");
  }
  const std::string ply = (d / "pointcloud.ply").string();
  if (fs::exists(ply)) {
    run.points = ReadPly(ply).points;
  } else {
    run.notes.push_back(ply + ": missing");
  }
  run.summary = ReadJsonIfAny((d / "summary.json").string(), &run.notes);
  if (fs::exists(d / "rs_frame.json") && fs::exists(d / "rs_frame_raw.png") &&
      fs::exists(d / "rs_frame_rectified.png")) {
    run.rs_frame = ReadJsonIfAny((d / "rs_frame.json").string(), &run.notes);
  }
  return run;
}

std::vector<int> KeyframeRowOfFrames(const ViewRun& run) {
  // Keyframe rows by time (keyframes.txt stamps are the making frames' times).
  auto row_at = [&](double t_s) {
    for (size_t k = 0; k < run.keyframes.size(); ++k) {
      if (std::abs(run.keyframes[k].t - t_s) < 1e-6) return static_cast<int>(k);
    }
    return -1;
  };
  std::map<int, int> row_of_id;  // the latest keyframe made with each id
  std::vector<int> rows;
  for (const ViewFrame& f : run.frames) {
    if (f.new_keyframe || f.state == "initialised") row_of_id[f.keyframe_id] = row_at(f.t_s);
    const auto it = row_of_id.find(f.keyframe_id);
    rows.push_back(it == row_of_id.end() ? -1 : it->second);
  }
  return rows;
}

}  // namespace rsslam::app
