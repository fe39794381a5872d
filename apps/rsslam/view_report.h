// The interactive report of `rsslam view` (and of demo, stability and run --view): one folder
// that opens from the file system in any current browser, with nothing fetched at view time.
//
//   index.html, view.css, view.js, plots.js   the page (apps/rsslam/view/, built into rsslam)
//   three.min.js, OrbitControls.js            Debian's three.js (libjs-three), built into rsslam
//   data.js                                   the runs, as one script setting RSSLAM_REPORT
//   run<N>_rs_raw.png, run<N>_rs_rectified.png   a rolling-shutter run's frame pair
//
// Browsers refuse fetch() / XHR of file:// URLs, so the data is a script loaded by <script src>.
// With a ground truth every run is aligned to it by the Sim(3) that `rsslam eval` fits (time
// association, Horn with scale), its errors are eval's (ATE, RPE over 1 s, Hedborg); without one,
// later runs are aligned to the first the same way. Point clouds are shuffled and cut to a
// budget (the page draws a prefix, which is a uniform sub-sample).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rsslam/eval/evaluate.h"

namespace rsslam::app {

struct ViewRunSource {
  std::string dir;   // a run folder of `rsslam run`
  std::string name;  // label; empty: the folder's name
};

// A table shown as is (the demo's comparison, the stability runs).
struct ViewTable {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string notes;
};

// An image shown with a caption (the demo's example frame); copied into the report.
struct ViewImage {
  std::string path;
  std::string caption;
};

struct ViewReportRequest {
  std::vector<ViewRunSource> runs;
  std::optional<eval::TrajectoryInput> gt;
  std::string out_dir;
  std::string title = "rsslam report";
  int64_t max_points = 400000;  // all runs together
  std::vector<ViewTable> tables;
  std::vector<ViewImage> images;
};

// Ground truth for a report from a file (TUM, KITTI or EuRoC csv, as eval guesses), its
// warnings printed to stderr.
eval::TrajectoryInput LoadViewGroundTruth(const std::string& path);

// Writes the report; returns the path of index.html. InputError on unreadable runs or an
// unwritable folder.
std::string WriteViewReport(const ViewReportRequest& request);

}  // namespace rsslam::app
