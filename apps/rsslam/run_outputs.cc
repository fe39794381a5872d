#include "run_outputs.h"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "point_cloud.h"
#include "rsslam/io/ply.h"
#include "rsslam/io/trajectory_io.h"
#include "rsslam/util/error.h"
#include "rsslam/util/timer.h"

namespace rsslam::app {

using system::FrameResult;
using system::SystemStats;

RunOutputWriter::RunOutputWriter(const std::string& out_dir, const OutputOptions& output)
    : dir_(out_dir), output_(output) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  const std::string path = (std::filesystem::path(out_dir) / "trajectory.txt").string();
  trajectory_ = std::fopen(path.c_str(), "w");
  if (!trajectory_) {
    throw InputError(out_dir, 0, "cannot write the output folder (create it or check permissions)");
  }
  std::fprintf(trajectory_,
               "# rsslam trajectory: timestamp tx ty tz qx qy qz qw (camera-to-world)\n");
  std::fflush(trajectory_);
  const std::string frames_path = (std::filesystem::path(out_dir) / "frames.csv").string();
  frames_ = std::fopen(frames_path.c_str(), "w");
  if (!frames_) throw InputError(frames_path, 0, "cannot write the output folder");
  std::fprintf(frames_,
               "index,t_s,state,keyframe_id,new_keyframe,good_fraction,final_cost,residual_to_"
               "contrast,v_x,v_y,v_z,w_x,w_y,w_z,loss_reason\n");
  std::fflush(frames_);
}

RunOutputWriter::~RunOutputWriter() {
  if (trajectory_) std::fclose(trajectory_);
  if (frames_) std::fclose(frames_);
}

void RunOutputWriter::OnFrame(const FrameResult& r) {
  Stopwatch watch;
  WriteFrame(r);
  frames_s_ += watch.ElapsedSeconds();
}

void RunOutputWriter::WriteFrame(const FrameResult& r) {
  const Vec6& nu = r.velocity;
  std::fprintf(frames_, "%lld,%.9f,%s,%d,%d,%.4f,%.4f,%.4f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%s\n",
               static_cast<long long>(r.index), r.t_s, ToString(r.state), r.keyframe_id,
               r.new_keyframe ? 1 : 0, r.good_fraction, r.final_cost, r.residual_to_contrast, nu(0),
               nu(1), nu(2), nu(3), nu(4), nu(5), r.loss_reason.c_str());
  std::fflush(frames_);
  if (!r.tracked()) {
    lost_frames_.push_back(r.index);
    ++loss_reasons_[r.loss_reason.empty() ? "unknown" : r.loss_reason];
    return;
  }
  const auto& q = r.T_w_c.so3().quaternion();
  const Vec3& t = r.T_w_c.translation();
  std::fprintf(trajectory_, "%.9f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", r.t_s, t.x(), t.y(), t.z(),
               q.x(), q.y(), q.z(), q.w());
  std::fflush(trajectory_);  // written as it goes: nothing finished is lost on a crash or Ctrl-C
  ++written_;
}

void RunOutputWriter::OnBadFrame(int64_t index, double t_s, const std::string& reason) {
  std::string quoted = reason;  // one CSV field
  std::replace(quoted.begin(), quoted.end(), '"', '\'');
  std::fprintf(frames_, "%lld,%.9f,unreadable,-1,0,0,0,0,0,0,0,0,0,0,\"%s\"\n",
               static_cast<long long>(index), t_s, quoted.c_str());
  std::fflush(frames_);
  lost_frames_.push_back(index);
  ++loss_reasons_["unreadable"];
  ++unreadable_;
}

void RunOutputWriter::WriteFinal(const system::System& system, const nlohmann::json& options,
                                 const nlohmann::json& extra) {
  const std::filesystem::path dir(dir_);
  // trajectory.txt was streamed with the keyframe poses of each moment; now every frame is
  // re-expressed through its keyframe's optimised pose. Written beside and renamed, so an
  // interruption here leaves the streamed file intact.
  if (trajectory_) {
    std::fclose(trajectory_);
    trajectory_ = nullptr;
  }
  Stopwatch watch;
  const Trajectory final_trajectory = system.FrameTrajectory();
  const std::filesystem::path tmp = dir / "trajectory.txt.partial";
  WriteTumTrajectory(tmp.string(), final_trajectory);
  std::filesystem::rename(tmp, dir / "trajectory.txt");
  WriteTumTrajectory((dir / "keyframes.txt").string(), system.KeyframeTrajectory());
  const double trajectories_s = watch.ElapsedSeconds();
  watch.Restart();
  const std::vector<PlyPoint> cloud = MakeCloud(system, output_.cloud);
  const double cloud_s = watch.ElapsedSeconds();
  watch.Restart();
  const int64_t points =
      WritePly((dir / "pointcloud.ply").string(), cloud, PlyFormat::kBinaryLittleEndian);
  const double ply_s = watch.ElapsedSeconds();
  const SystemStats& s = system.stats();
  nlohmann::json j;
  j["version"] = "0.1.0";
  j["frames"] = s.frames;
  j["tracked"] = s.tracked;
  j["lost"] = s.lost;
  j["relocalised"] = s.relocalised;
  j["recovery_guesses"] = s.recovery_guesses;
  j["rejected_frames"] = s.rejected_frames;
  j["reinitialisations"] = s.reinitialisations;
  j["keyframes"] = s.keyframes;
  j["depth_updates"] = s.depth_updates;
  j["depth_skipped_no_baseline"] = s.depth_skipped;
  j["depth_dropped_queue_full"] = s.depth_dropped_queue_full;
  j["depth_dropped_stale"] = s.depth_dropped_stale;
  j["window_solves"] = s.window_solves;
  j["window_rejected"] = s.window_rejected;
  j["window_depth_corrections"] = s.window_depth_corrections;
  j["runner"] = system::ToString(system.options().runner.mode);
  j["graph_edges"] = s.graph_edges;
  j["sim3_constraints"] = s.sim3_constraints;
  j["loop_constraints"] = s.loop_constraints;
  j["rejected_constraints"] = s.rejected_constraints;
  j["graph_optimisations"] = s.graph_optimisations;
  j["graph_whole_solves"] = s.graph_whole_solves;
  j["trajectory_lines"] = written_;
  j["pointcloud_points"] = points;
  j["keyframe_memory_mb"] = static_cast<double>(system.keyframe_memory_bytes()) / (1 << 20);
  const system::KeyframeStore::SpillStats spilled = system.keyframes_spilled();
  j["keyframes_on_disk"] = spilled.keyframes;
  j["keyframe_cache_mb"] = static_cast<double>(spilled.bytes) / (1 << 20);
  j["keyframe_cache_error"] = spilled.error;
  j["unreadable_frames"] = unreadable_;
  j["lost_frame_indices"] = lost_frames_;
  j["loss_reasons"] = loss_reasons_;
  j["timing_s"] = {{"rectify", s.times.rectify_s}, {"track", s.times.track_s},
                   {"depth", s.times.depth_s},     {"keyframe", s.times.keyframe_s},
                   {"graph", s.times.graph_s},     {"constraints", s.times.constraints_s},
                   {"view", s.times.view_s},       {"snapshot", s.times.snapshot_s},
                   {"window", s.times.window_s}};
  j["output_s"] = {{"frames", frames_s_},
                   {"final_trajectories", trajectories_s},
                   {"cloud", cloud_s},
                   {"ply", ply_s}};
  j["options"] = options;
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  std::ofstream out(dir / "summary.json");
  out << j.dump(2) << "\n";
  if (!out) throw InputError((dir / "summary.json").string(), 0, "cannot write file");
}

}  // namespace rsslam::app
