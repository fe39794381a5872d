// The files of a run (DESIGN.md §6), written so that no finished work is lost:
//   trajectory.txt  TUM, every tracked frame, real timestamps, one line flushed per frame as it
//                   is computed (a crash or Ctrl-C leaves every finished frame on disk); at the
//                   end rewritten with every frame re-expressed through its keyframe's pose after
//                   the final pose-graph optimisation;
//   frames.csv      one row per input frame: index, time, state, keyframe, tracking quality,
//                   why it was lost — flushed per frame like the trajectory;
//   keyframes.txt   TUM, keyframe poses after the final optimisation;
//   pointcloud.ply  binary PLY of the keyframes' semi-dense points (x y z, grey as r g b and
//                   intensity), readable by Open3D, PCL, MeshLab and CloudCompare;
//   summary.json    counts, losses, per-stage timing, the options used, seed and version.
#pragma once

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rsslam/system/observer.h"
#include "rsslam/system/options.h"
#include "rsslam/system/system.h"

namespace rsslam::system {

class RunOutputWriter : public Observer {
 public:
  // Creates `out_dir` and opens trajectory.txt; InputError when the folder is not writable.
  explicit RunOutputWriter(const std::string& out_dir);
  ~RunOutputWriter() override;
  RunOutputWriter(const RunOutputWriter&) = delete;
  RunOutputWriter& operator=(const RunOutputWriter&) = delete;

  void OnFrame(const FrameResult& result) override;

  // Writes keyframes.txt, pointcloud.ply and summary.json (with `extra` merged into the summary).
  void WriteFinal(const System& system, const nlohmann::json& extra);

  const std::string& dir() const { return dir_; }
  const std::vector<int64_t>& lost_frames() const { return lost_frames_; }

 private:
  std::string dir_;
  std::FILE* trajectory_ = nullptr;
  std::FILE* frames_ = nullptr;
  std::vector<int64_t> lost_frames_;
  std::map<std::string, int64_t> loss_reasons_;  // why frames were lost, with counts
  int64_t written_ = 0;
};

// Every option of the run, for summary.json.
nlohmann::json OptionsToJson(const SystemOptions& options);

}  // namespace rsslam::system
