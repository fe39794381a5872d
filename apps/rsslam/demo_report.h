// The demo's comparison (thesis chapter 4 setups): which setups it runs, one table row per setup,
// and the report files (table as text / Markdown / JSON, the example-frame panel).
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rsslam/eval/stability.h"
#include "rsslam/image/image.h"

namespace rsslam::app {

// One setup: which sequence of the simulated pair, and how the system treats rolling shutter.
struct DemoSetup {
  std::string name;             // table label, "RS/rectify"
  std::string sequence;         // "gs" or "rs" (simulated pair); ignored with --dataset
  std::string rolling_shutter;  // the --rolling-shutter value
};

// Every setup of the comparison, in table order. Adding a rolling-shutter mode to the demo is one
// line here; a setup whose mode this build of the system does not know is left out (DemoSetups
// says which), so the list can name a mode before it lands.
const std::vector<DemoSetup>& AllDemoSetups();
// The setups this build can run (`with_gs` false: the rolling-shutter ones only, for a user's
// sequence); `skipped` gets the names left out because the system lacks their mode.
std::vector<DemoSetup> DemoSetups(bool with_gs, std::vector<std::string>* skipped);
// "RS/rectify-rotation" -> "rs-rectify-rotation" (folder and file names).
std::string SetupSlug(const std::string& name);

// One row of the table: the run with the first seed, plus the stability experiment.
struct DemoRow {
  std::string setup;
  std::optional<double> ate_rmse_m;     // first-seed run vs ground truth, Sim(3)-aligned
  std::optional<double> hedborg_m2;     // eq. 3.16
  std::optional<double> hedborg_per_m;  // eq. 3.16 / reference length
  int64_t frames = 0, lost = 0;
  double frames_per_s = 0.0;
  eval::StabilityStats stability;  // μ_runs ± σ_runs
  int successes_wanted = 0, max_runs = 0;
  bool complete = true;
};

// The table's header and its cells, as the other forms below print them.
std::vector<std::string> DemoTableHeader();
std::vector<std::vector<std::string>> DemoTableCells(const std::vector<DemoRow>& rows);

// The table as the demo prints it (fixed-width, ASCII), as Markdown, and as JSON.
std::string DemoTableText(const std::vector<DemoRow>& rows);
std::string DemoTableMarkdown(const std::vector<DemoRow>& rows);
nlohmann::json DemoTableJson(const std::vector<DemoRow>& rows);

// Three equally sized grey images side by side with a white gap (the example-frame panel).
ImageF SideBySide(const std::vector<const ImageF*>& images, int gap_px = 8);
// Mean absolute grey difference over the pixels where `mask` (empty: all) is non-zero.
double MeanAbsDifference(const ImageF& a, const ImageF& b, const std::vector<uint8_t>& mask = {});

}  // namespace rsslam::app
