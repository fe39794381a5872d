#include "report_pages.h"

#include <cstdio>
#include <filesystem>

#include "rsslam/io/dataset.h"
#include "rsslam/io/trajectory_io.h"
#include "view_report.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

std::string Fixed(const std::optional<double>& v, const char* format) {
  if (!v) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, *v);
  return buf;
}

}  // namespace

std::string WriteDemoViewReport(const std::string& report_dir, const std::vector<DemoSetup>& setups,
                                const std::string& runs_root,
                                const std::vector<StabilityResult>& results,
                                const std::vector<DemoRow>& rows, const std::string& notes,
                                const std::optional<eval::TrajectoryInput>& gt,
                                const std::string& example_frame) {
  ViewReportRequest request;
  request.title = "rsslam demo";
  request.out_dir = report_dir;
  request.gt = gt;
  for (size_t i = 0; i < setups.size() && i < results.size(); ++i) {
    if (results[i].counted.empty()) continue;
    const std::string dir = (fs::path(runs_root) / SetupSlug(setups[i].name) / "runs").string();
    request.runs.push_back({SeedRunDir(dir, results[i].counted.front().seed), setups[i].name});
  }
  if (request.runs.empty()) return "";
  request.tables.push_back(
      {"The demo's comparison", DemoTableHeader(), DemoTableCells(rows), notes});
  if (!example_frame.empty() && fs::exists(example_frame)) {
    request.images.push_back({example_frame,
                              "Example frame: raw rolling shutter | rectified with the true motion "
                              "| global shutter"});
  }
  return WriteViewReport(request);
}

std::string WriteStabilityViewReport(const std::string& report_dir, const std::string& runs_dir,
                                     const StabilityResult& result,
                                     const std::optional<eval::TrajectoryInput>& gt,
                                     const std::string& title) {
  ViewReportRequest request;
  request.title = title;
  request.out_dir = report_dir;
  request.gt = gt;
  ViewTable table{"Stability runs (eqs. 3.6-3.7)",
                  {"seed", "outcome", "lost/frames", "keyframes", "ATE rmse [m]", "Hedborg [m2]",
                   "eps/L [m]", "frames/s"},
                  {},
                  ""};
  for (const StabilityRun& r : result.counted) {
    request.runs.push_back({SeedRunDir(runs_dir, r.seed), "seed " + std::to_string(r.seed)});
    char fps[32];
    std::snprintf(fps, sizeof(fps), "%.1f", r.frames_per_s);
    table.rows.push_back({std::to_string(r.seed), r.success ? "ok" : "LOST",
                          std::to_string(r.lost) + "/" + std::to_string(r.frames),
                          std::to_string(r.keyframes), Fixed(r.ate_rmse_m, "%.4f"),
                          Fixed(r.hedborg_m2, "%.5f"), Fixed(r.hedborg_per_m, "%.5f"), fps});
  }
  if (request.runs.empty()) return "";
  const auto& s = result.stats;
  table.notes = std::to_string(s.successes) + " successes in " + std::to_string(s.runs) +
                " runs; mu_runs " + Fixed(s.mean_runs, "%.3f") + ", sigma_runs " +
                Fixed(s.std_runs, "%.3f") + " (a success is a run without a lost frame).";
  request.tables.push_back(table);
  return WriteViewReport(request);
}

std::string WriteRunViewReport(const RunRequest& run) {
  ViewReportRequest request;
  const InputOptions& input = run.config.input;
  request.title = "rsslam run " + fs::path(input.dataset).lexically_normal().string();
  request.out_dir = (fs::path(run.out_dir) / "report").string();
  request.runs.push_back({run.out_dir, ""});
  const Dataset dataset = OpenDataset(input.dataset, ToDatasetOptions(input));
  if (dataset.ground_truth_kind == GroundTruthKind::kTumCamera) {
    request.gt = LoadViewGroundTruth(dataset.ground_truth_path);
  } else if (dataset.ground_truth_kind == GroundTruthKind::kAslBody) {
    const Calibration calib = LoadRunCalibration(input, dataset);
    TrajectoryFile f = ReadEurocGroundTruth(dataset.ground_truth_path,
                                            calib.T_body_cam ? *calib.T_body_cam : SE3());
    request.gt = eval::TrajectoryInput{f.path, f.poses, f.frame_index, f.has_times};
  }
  return WriteViewReport(request);
}

}  // namespace rsslam::app
