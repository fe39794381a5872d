// The files of a run (DESIGN.md §6), written so that no finished work is lost:
//   trajectory.txt  TUM, every tracked frame, real timestamps, one line flushed per frame as it
//                   is computed (a crash or Ctrl-C leaves every finished frame on disk); at the
//                   end rewritten with every frame re-expressed through its keyframe's pose after
//                   the final pose-graph optimisation;
//   frames.csv      one row per input frame: index, time, state, keyframe, tracking quality,
//                   why it was lost (state "unreadable" for a frame that could not be read) —
//                   flushed per frame like the trajectory;
//   keyframes.txt   TUM, keyframe poses after the final optimisation;
//   pointcloud.ply  binary PLY of the keyframes' semi-dense points (x y z, grey as r g b and
//                   intensity), readable by Open3D, PCL, MeshLab and CloudCompare; sub-sampled
//                   as OutputOptions::cloud says (point_cloud.h);
//   summary.json    counts, losses, per-stage timing, the options used, seed and version.
#pragma once

#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rsslam/system/observer.h"
#include "rsslam/system/system.h"
#include "run_config.h"

namespace rsslam::app {

class RunOutputWriter : public system::Observer {
 public:
  // Creates `out_dir` and opens trajectory.txt; InputError when the folder is not writable.
  RunOutputWriter(const std::string& out_dir, const OutputOptions& output = {});
  ~RunOutputWriter() override;
  RunOutputWriter(const RunOutputWriter&) = delete;
  RunOutputWriter& operator=(const RunOutputWriter&) = delete;

  void OnFrame(const system::FrameResult& result) override;
  // A frame that could not be read: a row in frames.csv (it counts as lost).
  void OnBadFrame(int64_t index, double t_s, const std::string& reason);

  // Writes keyframes.txt, pointcloud.ply and summary.json: the run's counts and timings, its
  // `options` (a config that repeats the run) and `extra` merged in, and the time these files
  // took (summary.json's "output_s"; the file itself is written last).
  void WriteFinal(const system::System& system, const nlohmann::json& options,
                  const nlohmann::json& extra);

  const std::string& dir() const { return dir_; }
  const std::vector<int64_t>& lost_frames() const { return lost_frames_; }

 private:
  void WriteFrame(const system::FrameResult& result);

  std::string dir_;
  OutputOptions output_;
  double frames_s_ = 0;  // writing trajectory.txt and frames.csv as the run goes
  std::FILE* trajectory_ = nullptr;
  std::FILE* frames_ = nullptr;
  std::vector<int64_t> lost_frames_;
  int64_t unreadable_ = 0;
  std::map<std::string, int64_t> loss_reasons_;  // why frames were lost, with counts
  int64_t written_ = 0;
};

}  // namespace rsslam::app
