// `rsslam stability --collect DIR` (stability_plan.h): every setup of a plan from its finished
// runs, with the local runner's rule and summary, then the sweep's table.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "report_pages.h"
#include "rsslam/util/error.h"
#include "stability_plan.h"
#include "view_report.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

struct CollectedSetup {
  std::string name, slug, gt;
  nlohmann::json setup;    // setup.json of its runs
  nlohmann::json summary;  // its stability.json
  StabilityResult result;
  size_t finished = 0;  // result files read
};

nlohmann::json ReadPlanJson(const fs::path& dir) {
  const fs::path path = dir / "plan.json";
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), 0, "no plan here (made by --plan DIR)");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || j.value("format", "") != "rsslam-plan-1" || !j.contains("setups"))
    throw InputError(path.string(), 0, "expected a plan written by rsslam stability --plan");
  return j;
}

StabilityOptions PlanStability(const nlohmann::json& plan) {
  StabilityOptions o;
  o.successes = plan.at("successes").get<int>();
  o.max_runs = plan.at("max_runs").get<int>();
  o.first_seed = plan.at("first_seed").get<uint64_t>();
  o.Check();
  return o;
}

void WriteTextFile(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp" + std::to_string(::getpid());  // collects may overlap
  {
    std::ofstream out(tmp);
    out << text;
    if (!out) throw InputError(path.string(), 0, "cannot write");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw InputError(path.string(), 0, "cannot write: " + ec.message());
}

std::string SeedList(const std::vector<uint64_t>& seeds) {
  std::string s;
  for (uint64_t seed : seeds) s += (s.empty() ? "" : ", ") + std::to_string(seed);
  return s;
}

// One setup: its stability.csv (every finished run in seed order, so a local `rsslam stability
// --out` can resume it), stability.json and report/, as a local experiment writes them.
CollectedSetup CollectSetup(const fs::path& dir, const nlohmann::json& entry,
                            const StabilityOptions& o) {
  CollectedSetup c;
  c.name = entry.at("name").get<std::string>();
  c.slug = entry.at("slug").get<std::string>();
  c.gt = entry.value("gt", "");
  c.setup = entry.at("setup");
  const fs::path setup_dir = dir / c.slug;
  const std::map<uint64_t, StabilityRun> done = ReadRunResults(setup_dir.string());
  c.finished = done.size();
  c.result = StabilityFromRuns(done, o);
  std::string csv = StabilityCsvHeader() + "\n";
  for (const auto& [seed, run] : done) csv += StabilityCsvRow(run) + "\n";
  WriteTextFile(setup_dir / "stability.csv", csv);

  c.summary = StabilitySummaryJson(c.result, o);
  c.summary["setup"] = c.setup;
  c.summary["ground_truth"] = c.gt;
  c.summary["plan"] = {{"runs_planned", o.max_runs},
                       {"runs_finished", c.finished},
                       {"runs_used", c.result.counted.size()},
                       {"missing_seeds", c.result.missing}};
  WriteJsonFile((setup_dir / "stability.json").string(), c.summary);
  std::optional<eval::TrajectoryInput> gt;
  if (!c.gt.empty()) gt = LoadGroundTruth(c.gt);
  WriteStabilityViewReport((setup_dir / "report").string(), (setup_dir / "runs").string(), c.result,
                           gt,
                           "rsslam stability " + c.setup["input"].value("dataset", std::string()));
  return c;
}

std::string Fixed(const nlohmann::json& v, const char* format) {
  if (!v.is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v.get<double>());
  return buf;
}

std::vector<std::string> SweepHeader() {
  return {"setup",          "mode",
          "readout [s]",    "runs used/planned",
          "successes",      "mu_runs +- sigma",
          "ATE mean [m]",   "ATE min..max [m]",
          "eps/L mean [m]", "status"};
}

std::vector<std::string> SweepCells(const CollectedSetup& c, const StabilityOptions& o) {
  const nlohmann::json& s = c.summary;
  const double readout = c.setup["input"].value("readout_s", -1.0);
  char readout_text[32] = "calib.";
  if (readout >= 0) std::snprintf(readout_text, sizeof(readout_text), "%.4f", readout);
  const auto& ate = s["ate_rmse_m"];
  const std::string status =
      c.result.complete ? "complete" : "missing seeds " + SeedList(c.result.missing);
  return {
      c.name,
      c.setup["rolling_shutter"].value("mode", std::string("?")),
      readout_text,
      std::to_string(c.result.counted.size()) + "/" + std::to_string(o.max_runs),
      std::to_string(s["successes"].get<int>()) + "/" + std::to_string(o.successes),
      Fixed(s["mean_runs"], "%.3f") + " +- " + Fixed(s["std_runs"], "%.3f"),
      ate["n"].get<int>() > 0 ? Fixed(ate["mean"], "%.4f") : "-",
      ate["n"].get<int>() > 0 ? Fixed(ate["min"], "%.4f") + ".." + Fixed(ate["max"], "%.4f") : "-",
      s["hedborg_per_m"]["n"].get<int>() > 0 ? Fixed(s["hedborg_per_m"]["mean"], "%.5f") : "-",
      status};
}

std::string TextTable(const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width;
  for (const auto& row : rows) {
    width.resize(std::max(width.size(), row.size()), 0);
    for (size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  std::ostringstream out;
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      const std::string pad(width[c] - row[c].size(), ' ');
      out << (c == 0 ? row[c] + pad : "  " + pad + row[c]);
    }
    out << "\n";
  }
  return out.str();
}

std::string MarkdownTable(const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream out;
  for (size_t r = 0; r < rows.size(); ++r) {
    out << "|";
    for (const std::string& cell : rows[r]) out << " " << cell << " |";
    out << "\n";
    if (r == 0) {
      out << "|";
      for (size_t c = 0; c < rows[0].size(); ++c) out << (c == 0 ? "---|" : "---:|");
      out << "\n";
    }
  }
  return out.str();
}

// The sweep's report: one row per setup, and the first counted run of each when they share a
// ground truth (one motion; otherwise their trajectories are not comparable in one view).
void WriteSweepReport(const fs::path& dir, const std::vector<CollectedSetup>& setups,
                      const std::vector<std::vector<std::string>>& cells, const std::string& title,
                      const std::string& notes) {
  ViewReportRequest request;
  request.title = title;
  request.out_dir = (dir / "report").string();
  bool one_gt = true;
  for (const CollectedSetup& c : setups) one_gt = one_gt && c.gt == setups.front().gt;
  if (one_gt && !setups.front().gt.empty()) request.gt = LoadGroundTruth(setups.front().gt);
  for (const CollectedSetup& c : setups) {
    if (!one_gt || c.result.counted.empty()) continue;
    request.runs.push_back(
        {SeedRunDir((dir / c.slug / "runs").string(), c.result.counted.front().seed), c.name});
  }
  if (request.runs.empty()) return;  // each setup's own report/ has its runs
  request.tables.push_back({"The sweep (eqs. 3.6-3.7 per setup)", SweepHeader(),
                            std::vector<std::vector<std::string>>(cells.begin() + 1, cells.end()),
                            notes});
  WriteViewReport(request);
}

void PrintSetup(const CollectedSetup& c, const StabilityOptions& o, size_t index, size_t count) {
  const eval::StabilityStats& s = c.result.stats;
  std::printf("%s: %d successes in %d runs, r_i:", c.name.c_str(), s.successes, s.runs);
  for (int r : s.runs_per_success) std::printf(" %d", r);
  std::printf("; used %zu of the %d planned runs (%zu finished)\n", c.result.counted.size(),
              o.max_runs, c.finished);
  if (c.result.missing.empty()) return;
  std::string lines;
  for (uint64_t seed : c.result.missing) {
    lines +=
        (lines.empty() ? "" : ", ") + std::to_string((seed - o.first_seed) * count + index + 1);
  }
  std::printf("  missing: seed%s %s (jobs.txt line%s %s)\n",
              c.result.missing.size() == 1 ? "" : "s", SeedList(c.result.missing).c_str(),
              c.result.missing.size() == 1 ? "" : "s", lines.c_str());
}

}  // namespace

bool CollectPlan(const std::string& dir_arg) {
  const fs::path dir = fs::absolute(dir_arg).lexically_normal();
  const nlohmann::json plan = ReadPlanJson(dir);
  StabilityOptions o;
  try {
    o = PlanStability(plan);
  } catch (const nlohmann::json::exception& e) {
    throw InputError((dir / "plan.json").string(), 0, e.what());
  }
  std::vector<CollectedSetup> setups;
  std::vector<std::vector<std::string>> cells = {SweepHeader()};
  nlohmann::json sweep = nlohmann::json::array();
  bool complete = true;
  const size_t count = plan["setups"].size();
  for (size_t i = 0; i < count; ++i) {
    setups.push_back(CollectSetup(dir, plan["setups"][i], o));
    const CollectedSetup& c = setups.back();
    PrintSetup(c, o, i, count);
    cells.push_back(SweepCells(c, o));
    sweep.push_back({{"name", c.name}, {"slug", c.slug}, {"stability", c.summary}});
    complete = complete && c.result.complete;
  }
  const std::string notes =
      "Per setup: runs in seed order from seed " + std::to_string(o.first_seed) + " until " +
      std::to_string(o.successes) + " successes (eq. 3.6, at most " + std::to_string(o.max_runs) +
      " runs; a success is a run without a lost frame); mu_runs +- sigma_runs (eqs. 3.6-3.7); "
      "ATE RMSE after Sim(3) alignment and Hedborg's error per length (eq. 3.16) over the "
      "counted successful runs.";
  const std::string table = TextTable(cells);
  WriteTextFile(dir / "sweep.md", "# " + plan.value("title", std::string("rsslam sweep")) + "\n\n" +
                                      MarkdownTable(cells) + "\n" + notes + "\n");
  WriteJsonFile((dir / "sweep.json").string(),
                {{"title", plan.value("title", "")}, {"complete", complete}, {"setups", sweep}});
  WriteSweepReport(dir, setups, cells, plan.value("title", std::string("rsslam sweep")), notes);
  std::printf("\n%s\n%s\n", table.c_str(), notes.c_str());
  std::printf(
      "collected into %s (sweep.md, sweep.json, report/; per setup stability.csv, "
      "stability.json, report/)\n",
      dir.string().c_str());
  if (!complete) {
    std::printf(
        "incomplete: run the missing lines of jobs.txt (or the launcher again: finished "
        "jobs end at once), then collect again\n");
  }
  return complete;
}

}  // namespace rsslam::app
