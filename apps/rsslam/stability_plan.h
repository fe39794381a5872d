// Experiments at cluster scale (docs/scale-out.md): a stability experiment (eqs. 3.6–3.7), or a
// sweep of them, written as a plan of independent runs for GNU parallel or a Slurm job array,
// and collected afterwards into the files a local `rsslam stability` writes.
//
// A plan folder holds
//   plan.json                        what was planned: setups, N, max runs, first seed, resources
//   jobs.txt                         one self-contained rsslam command per run, seed-major
//   run-parallel.sh, run-slurm.sbatch   the launchers (plan_launchers.h)
//   <slug>/                          one setup, laid out as `rsslam stability --out <slug>`:
//     config.json, setup.json        the options of its runs (every one but the seed)
//     results/seed_NNNN.csv          one finished run's row, written whole (temporary + rename)
//     runs/seed_NNNN/                that run's outputs
//     stability.csv, stability.json, report/   written by collect
//   sweep.md, sweep.json, report/    written by collect: one row per setup
//
// Every run is the one a local experiment makes for its seed (RunSeed with the same options),
// and collect computes the outcome with the local runner's own rule (StabilityFromRuns), so a
// collected experiment equals a local one run for run.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_config.h"
#include "stability_runner.h"

namespace rsslam::app {

// What the runs of an experiment are made with: every option but the seed, which the experiment
// chooses, and the first seed. A resume or a job with another setup is refused.
nlohmann::json SetupJson(const RunConfig& config, const StabilityOptions& stability);
// Refuses (InputError naming the option) when <out>/setup.json holds another setup; writes it
// when missing. `must_exist`: a missing file is an error too (a job of a plan).
void CheckSetupFile(const std::string& out, const nlohmann::json& setup, bool must_exist);

// One setup of a plan.
struct PlannedSetup {
  std::string name;  // table label, e.g. "seq rectify readout 0.03"
  std::string slug;  // its folder in the plan
  RunConfig config;  // the seed is chosen per run
  std::string gt;    // ground truth for ATE / Hedborg; may be empty
};

struct Plan {
  std::string kind = "stability";  // or "demo": which command planned it
  std::string title;
  StabilityOptions stability;  // every setup plans max_runs seeds from first_seed
  std::vector<PlannedSetup> setups;
};

// Writes the plan into `dir` (created; a folder with another plan is refused, the same plan is
// rewritten and its finished runs kept), then runs the first job of each dataset here to
// measure the CPUs, memory and time a task needs (its result is kept: that job is done).
void WritePlan(const std::string& dir, const Plan& plan);

// The result file of one run of a setup folder, and writing it whole (temporary + rename).
std::string RunResultPath(const std::string& setup_dir, uint64_t seed);
void WriteRunResult(const std::string& path, const StabilityRun& run);
// Every finished run of a setup folder, by seed. InputError naming a malformed file.
std::map<uint64_t, StabilityRun> ReadRunResults(const std::string& setup_dir);

// Collects every setup of the plan in `dir` (see above); prints what is missing. Safe to repeat.
// Returns true when every setup is complete.
bool CollectPlan(const std::string& dir);

}  // namespace rsslam::app
