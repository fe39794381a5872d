#include "rsslam/system/run_outputs.h"

#include <filesystem>
#include <fstream>

#include "rsslam/io/trajectory_io.h"
#include "rsslam/util/error.h"

namespace rsslam::system {

RunOutputWriter::RunOutputWriter(const std::string& out_dir) : dir_(out_dir) {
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

void RunOutputWriter::WriteFinal(const System& system, const nlohmann::json& extra) {
  const std::filesystem::path dir(dir_);
  // trajectory.txt was streamed with the keyframe poses of each moment; now every frame is
  // re-expressed through its keyframe's optimised pose. Written beside and renamed, so an
  // interruption here leaves the streamed file intact.
  if (trajectory_) {
    std::fclose(trajectory_);
    trajectory_ = nullptr;
  }
  const Trajectory final_trajectory = system.FrameTrajectory();
  const std::filesystem::path tmp = dir / "trajectory.txt.partial";
  WriteTumTrajectory(tmp.string(), final_trajectory);
  std::filesystem::rename(tmp, dir / "trajectory.txt");
  WriteTumTrajectory((dir / "keyframes.txt").string(), system.KeyframeTrajectory());
  const auto cloud = system.PointCloud();
  const int64_t points =
      WritePly((dir / "pointcloud.ply").string(), cloud, PlyFormat::kBinaryLittleEndian);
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
  j["depth_rerectified"] = s.depth_rerectified;
  j["runner"] = ToString(system.options().runner.mode);
  j["graph_edges"] = s.graph_edges;
  j["sim3_constraints"] = s.sim3_constraints;
  j["loop_constraints"] = s.loop_constraints;
  j["rejected_constraints"] = s.rejected_constraints;
  j["graph_optimisations"] = s.graph_optimisations;
  j["trajectory_lines"] = written_;
  j["pointcloud_points"] = points;
  j["lost_frame_indices"] = lost_frames_;
  j["loss_reasons"] = loss_reasons_;
  j["timing_s"] = {{"rectify", s.times.rectify_s}, {"track", s.times.track_s},
                   {"depth", s.times.depth_s},     {"keyframe", s.times.keyframe_s},
                   {"graph", s.times.graph_s},     {"constraints", s.times.constraints_s},
                   {"view", s.times.view_s},       {"snapshot", s.times.snapshot_s}};
  j["options"] = OptionsToJson(system.options());
  for (auto it = extra.begin(); it != extra.end(); ++it) j[it.key()] = it.value();
  std::ofstream out(dir / "summary.json");
  out << j.dump(2) << "\n";
  if (!out) throw InputError((dir / "summary.json").string(), 0, "cannot write file");
}

nlohmann::json OptionsToJson(const SystemOptions& o) {
  nlohmann::json j;
  j["seed"] = o.seed;
  j["camera"] = {{"width", o.camera.width}, {"height", o.camera.height}, {"fx", o.camera.fx},
                 {"fy", o.camera.fy},       {"cx", o.camera.cx},         {"cy", o.camera.cy}};
  j["timing"] = {{"readout_s", o.timing.readout_s},
                 {"inter_frame_delay_s", o.timing.inter_frame_delay_s},
                 {"row_order", o.timing.row_order == RowOrder::kTopToBottom ? "top_to_bottom"
                                                                            : "bottom_to_top"}};
  j["rolling_shutter"] = {
      {"mode", ToString(o.rolling_shutter.mode)},
      {"motion", ToString(o.rolling_shutter.motion)},
      {"extra_iterations", o.rolling_shutter.extra_iterations},
      {"extra_pass_coarsest_level", o.rolling_shutter.extra_pass_coarsest_level},
      {"rectify_during_bootstrap", o.rolling_shutter.rectify_during_bootstrap},
      {"new_keyframe_when_rectification_starts",
       o.rolling_shutter.new_keyframe_when_rectification_starts},
      {"velocity_window_s", o.rolling_shutter.velocity_window_s},
      {"bootstrap_velocity_window_s", o.rolling_shutter.bootstrap_velocity_window_s},
      {"translation_depth", ToString(o.rolling_shutter.translation_depth)},
      {"rectify_relocalisation", o.rolling_shutter.rectify_relocalisation},
      {"aware_prior_weight_v", o.rolling_shutter.aware_prior_weight_v},
      {"aware_prior_weight_w", o.rolling_shutter.aware_prior_weight_w},
      {"aware_depth", ToString(o.rolling_shutter.aware_depth)},
      {"aware_keyframe", ToString(o.rolling_shutter.aware_keyframe)},
      {"raw_keyframe_velocity_max_dt_s", o.rolling_shutter.raw_keyframe_velocity_max_dt_s},
      {"aware_motion_prior_weight_v", o.rolling_shutter.aware_motion_prior_weight_v},
      {"aware_motion_prior_weight_w", o.rolling_shutter.aware_motion_prior_weight_w},
      {"aware_motion_window_s", o.rolling_shutter.aware_motion_window_s},
      {"aware_motion_trend", o.rolling_shutter.aware_motion_trend},
      {"aware_motion_trend_window_s", o.rolling_shutter.aware_motion_trend_window_s},
      {"aware_motion_trend_fit_window_s", o.rolling_shutter.aware_motion_trend_fit_window_s},
      {"aware_motion_trend_fit_max_rms_rad", o.rolling_shutter.aware_motion_trend_fit_max_rms_rad},
      {"aware_motion_trend_fit_target", o.rolling_shutter.aware_motion_trend_fit_target},
      {"aware_motion_huber_v", o.rolling_shutter.aware_motion_huber_v},
      {"aware_motion_huber_w", o.rolling_shutter.aware_motion_huber_w},
      {"aware_free_velocity_coarsest_level", o.rolling_shutter.aware_free_velocity_coarsest_level},
      {"aware_velocity_relative_to_target", o.rolling_shutter.aware_velocity_relative_to_target},
      {"aware_hessian_per_level", o.rolling_shutter.aware_hessian_per_level},
      {"aware_translation_depth", ToString(o.rolling_shutter.aware_translation_depth)},
      {"plane_depth", o.rolling_shutter.rectifier.plane_depth},
      {"grid_step_px", o.rolling_shutter.rectifier.grid_step_px},
      {"interpolation",
       o.rolling_shutter.rectifier.interpolation == rs::RectifyInterpolation::kBicubic
           ? "bicubic"
           : "bilinear"}};
  const auto& t = o.tracking;
  j["tracking"] = {{"pyramid_levels", o.reference.num_levels},
                   {"coarsest_level", t.coarsest_level},
                   {"finest_level", t.finest_level},
                   {"max_iterations", t.max_iterations},
                   {"convergence_eps", t.convergence_eps},
                   {"two_sigma_i_sq", t.two_sigma_i_sq},
                   {"huber_k", t.huber_k},
                   {"min_good_per_pixel", t.min_good_per_pixel},
                   {"min_good_fraction", t.min_good_fraction},
                   {"max_final_cost", t.max_final_cost},
                   {"estimate_affine", t.estimate_affine},
                   {"predicted_convergence", t.predicted_convergence},
                   // Whether the AVX2 kernel may be used, and whether it was (results differ in
                   // the last bits between the two kernels).
                   {"allow_avx2", t.allow_avx2},
                   {"avx2_kernel", t.allow_avx2 && SE3Tracker::Avx2KernelAvailable()}};
  const auto& d = o.depth;
  j["depth"] = {{"min_gradient", d.stereo.min_gradient},
                {"max_ssd", d.stereo.max_ssd},
                {"best_ratio", d.stereo.best_ratio},
                {"sigma_line_px", d.stereo.sigma_line_px},
                {"sigma_intensity", d.stereo.sigma_intensity},
                {"max_var", d.fusion.max_var},
                {"regularize_radius", d.regularize.radius},
                {"fill_holes", d.regularize.fill_holes},
                {"random_init", {d.init.random_min, d.init.random_max, d.init.random_var}},
                {"initial_validity", d.init.initial_validity},
                {"min_mean_parallax_px", d.min_mean_parallax_px},
                {"num_threads", d.num_threads}};
  j["keyframes"] = {{"dist_weight", o.keyframes.dist_weight},
                    {"usage_weight", o.keyframes.usage_weight},
                    {"threshold", o.keyframes.threshold}};
  j["bootstrap_frames"] = o.bootstrap_frames;
  j["runner"] = {{"mode", ToString(o.runner.mode)},
                 {"mapping_queue_frames", o.runner.mapping_queue_frames},
                 {"max_mapping_lag_frames", o.runner.max_mapping_lag_frames},
                 {"lockstep_bootstrap", o.runner.lockstep_bootstrap},
                 {"mapping_depth_threads", o.runner.mapping_depth_threads},
                 {"graph_thread_nice", o.runner.graph_thread_nice}};
  j["bootstrap_keyframe_updates"] = o.bootstrap_keyframe_updates;
  j["bootstrap_keyframe_max_usage"] = o.bootstrap_keyframe_max_usage;
  j["bootstrap_replay"] = {{"frames", o.bootstrap_replay.frames},
                           {"max_keyframes", o.bootstrap_replay.max_keyframes},
                           {"min_coverage", o.bootstrap_replay.min_coverage}};
  j["relocalisation_candidates"] = o.relocalisation.max_candidates;
  j["loss"] = {{"max_cost_over_median", o.loss.max_cost_over_median},
               {"cost_history_frames", o.loss.cost_history_frames}};
  j["pose_graph"] = {{"max_iterations", o.pose_graph.max_iterations},
                     {"huber_delta", o.pose_graph.huber_delta}};
  const auto& lc = o.loop.constraints;
  j["loop"] = {{"enabled", o.loop.enabled},
               {"keep_odometry_edge", o.loop.keep_odometry_edge},
               {"optimise_every_keyframes", o.loop.optimise_every_keyframes},
               {"min_loop_id_gap", o.loop.min_loop_id_gap},
               {"alignment_cache_keyframes", o.loop.alignment_cache_keyframes},
               {"max_distance", lc.candidates.max_distance},
               {"max_view_angle_deg", lc.candidates.max_view_angle_deg},
               {"num_recent_excluded", lc.candidates.num_recent_excluded},
               {"max_candidates", lc.candidates.max_candidates},
               {"max_near_candidates", lc.candidates.max_near_candidates},
               {"reciprocal_max_translation", lc.reciprocal.max_translation},
               {"reciprocal_max_rotation_deg", lc.reciprocal.max_rotation_deg},
               {"reciprocal_max_log_scale", lc.reciprocal.max_log_scale},
               {"information_scale", lc.reciprocal.information_scale},
               {"sim3_finest_level", lc.tracker.finest_level},
               {"sim3_coarsest_level", lc.tracker.coarsest_level}};
  return j;
}

}  // namespace rsslam::system
