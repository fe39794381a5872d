// The interactive report (view_report.h) for the commands that make runs: the first run of each
// demo setup with the demo's table and example frame, the counted runs of a stability
// experiment with their table, and one run of `rsslam run --view` against its dataset's own
// ground truth. Each writes <folder>/index.html and returns its path.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "demo_report.h"
#include "rsslam/eval/evaluate.h"
#include "run_pipeline.h"
#include "stability_runner.h"

namespace rsslam::app {

// `runs_root` holds each setup's <slug>/runs/seed_NNNN/ (as the demo writes them);
// `example_frame` may be empty.
std::string WriteDemoViewReport(const std::string& report_dir, const std::vector<DemoSetup>& setups,
                                const std::string& runs_root,
                                const std::vector<StabilityResult>& results,
                                const std::vector<DemoRow>& rows, const std::string& notes,
                                const std::optional<eval::TrajectoryInput>& gt,
                                const std::string& example_frame);

std::string WriteStabilityViewReport(const std::string& report_dir, const std::string& runs_dir,
                                     const StabilityResult& result,
                                     const std::optional<eval::TrajectoryInput>& gt,
                                     const std::string& title);

// Into <out_dir>/report/; the ground truth is the dataset's own when it has one (TUM
// groundtruth.txt, or an ASL body ground truth moved to the camera by the calibration's T_BS).
std::string WriteRunViewReport(const RunRequest& request);

}  // namespace rsslam::app
