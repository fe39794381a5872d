// rsslam view: an interactive report of one or more runs (view_report.h) that opens from the
// file system: the map, the keyframes, the trajectories (and a ground truth, aligned as eval
// aligns), a replay of the run, the error and tracking-quality plots and the eval table.
#include <iostream>
#include <memory>

#include "commands.h"
#include "rsslam/util/error.h"
#include "view_report.h"

namespace rsslam::app {
namespace {

struct ViewFlags {
  std::vector<std::string> runs;
  std::vector<std::string> names;
  std::string gt;
  std::string out;
  std::string title = "rsslam report";
  int64_t max_points = ViewReportRequest{}.max_points;
};

int RunView(const ViewFlags& f) {
  if (!f.names.empty() && f.names.size() != f.runs.size()) {
    throw InputError("", 0, "--name: expected one name per run folder");
  }
  if (f.max_points < 0) throw InputError("", 0, "--max-points must be >= 0");
  ViewReportRequest request;
  for (size_t i = 0; i < f.runs.size(); ++i) {
    request.runs.push_back({f.runs[i], f.names.empty() ? "" : f.names[i]});
  }
  if (!f.gt.empty()) request.gt = LoadViewGroundTruth(f.gt);
  request.out_dir = f.out;
  request.title = f.title;
  request.max_points = f.max_points;
  const std::string index = WriteViewReport(request);
  std::cout << "report: " << index << "\n";
  return 0;
}

}  // namespace

void AddViewCommand(CLI::App& app, Action* action) {
  auto f = std::make_shared<ViewFlags>();
  CLI::App* sub = app.add_subcommand(
      "view", "Write an interactive 3D report of runs (open its index.html in a browser)");
  sub->add_option("runs", f->runs, "Run folders of rsslam run")->required()->expected(1, -1);
  sub->add_option("--gt", f->gt,
                  "Ground truth (TUM, KITTI or EuRoC csv): runs aligned to it (Sim(3), as eval) "
                  "and their errors shown");
  sub->add_option("--out", f->out, "Report folder (index.html and its files)")->required();
  sub->add_option("--name", f->names, "Label of each run, in order (default: folder names)");
  sub->add_option("--title", f->title, "Title of the page")->capture_default_str();
  sub->add_option("--max-points", f->max_points,
                  "Points embedded, all runs together (a uniform sub-sample of larger maps)")
      ->capture_default_str();
  sub->callback([f, action] { *action = [f] { return RunView(*f); }; });
}

}  // namespace rsslam::app
