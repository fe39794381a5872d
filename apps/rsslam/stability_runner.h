// Tracking stability by repeated runs (thesis §3.2 "Tracking stability", eqs. 3.6–3.7), shared by
// `rsslam stability` and `rsslam demo`.
//
// An experiment runs the system with seeds s0, s0+1, … until N runs have succeeded (a run
// succeeds when no frame was lost) or `max_runs` seeds were used. The statistics are those of the
// outcomes in seed order, so they do not depend on how many runs go at once: with J jobs, up to
// J−1 runs past the N-th success may finish too; they are kept in the CSV but not counted.
//
// Every finished run is appended to the experiment's CSV as one line, written with a single write
// and flushed, before the next run is started; an interrupted run is not written. Reading the CSV
// back (a torn last line from a killed process is dropped) gives the runs already made, and only
// the missing seeds are run: interrupted work resumes from the CSV.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "rsslam/eval/evaluate.h"
#include "rsslam/eval/stability.h"
#include "run_pipeline.h"

namespace rsslam::app {

// One finished run (one CSV row).
struct StabilityRun {
  uint64_t seed = 0;
  bool success = false;  // no frame lost
  int64_t frames = 0, tracked = 0, lost = 0, relocalised = 0, reinitialisations = 0, keyframes = 0;
  double wall_s = 0.0, frames_per_s = 0.0;
  // Against the ground truth when there is one (absent otherwise or when the run's trajectory
  // cannot be compared, e.g. fewer than 3 tracked frames): ATE RMSE after Sim(3) alignment and
  // Hedborg's error (eq. 3.16) as area and per reference length.
  std::optional<double> ate_rmse_m, hedborg_m2, hedborg_per_m;
};

struct StabilityOptions {
  int successes = 10;  // N: successful runs wanted
  int max_runs = 50;  // give up after this many runs (seeds first_seed … first_seed+max_runs−1)
  uint64_t first_seed = 0;  // seed of the first run
  void Check() const;       // InputError
};

// Runs the system once with a seed; std::nullopt when it was interrupted through `stop` (such a
// run is not recorded). May throw InputError.
using SeedRunner =
    std::function<std::optional<StabilityRun>(uint64_t seed, const std::atomic<bool>* stop)>;

struct StabilityExperiment {
  std::string name;      // for progress lines
  std::string csv_path;  // created if missing; resumed from if present
  StabilityOptions options;
  SeedRunner run;
};

struct StabilityResult {
  std::vector<StabilityRun> counted;  // seed order, up to and including the N-th success
  std::vector<StabilityRun> ignored;  // finished after the N-th success (parallel jobs), in the CSV
  std::vector<uint64_t> missing;      // seeds the outcome still needs that have not finished
  eval::StabilityStats stats;         // of `counted` (eqs. 3.6–3.7)
  int resumed = 0;                    // runs read back from the CSV
  bool complete = false;              // N successes or max_runs runs; false if interrupted
};

// One past the last seed the outcome needs (eq. 3.6's runs until the N-th success): the seed
// after the N-th success among the finished runs `done` (by seed); else the end of the allowed
// seeds. Seeds below it that are missing must still run; seeds above cannot change the outcome.
uint64_t NeededSeedEnd(const std::map<uint64_t, StabilityRun>& done, const StabilityOptions& o);
// The outcome of the finished runs, as the runner computes it: the counted runs in seed order
// from the first seed up to the first missing one, their statistics (eqs. 3.6–3.7), and complete
// when no needed seed is missing.
StabilityResult StabilityFromRuns(const std::map<uint64_t, StabilityRun>& done,
                                  const StabilityOptions& o);

// Called after each finished run (from the thread that ran it, one call at a time).
using RunReport = std::function<void(const StabilityExperiment&, const StabilityRun&)>;

// Runs every experiment with `jobs` runs at once (threads, each run its own System), the
// experiments' runs in list order. Ctrl-C: set `*stop`; running runs end at their next frame,
// nothing new starts, the CSVs hold every finished run and the results say incomplete. When a run
// throws, `*stop` is set, the other runs end, and the first exception is rethrown.
std::vector<StabilityResult> RunStabilityExperiments(
    const std::vector<StabilityExperiment>& experiments, int jobs, std::atomic<bool>* stop,
    const RunReport& report = nullptr);

// The CSV (header + one row per run). A missing file reads as no runs. InputError with the line
// on a wrong header, a malformed row or a repeated seed.
std::vector<StabilityRun> ReadStabilityCsv(const std::string& path);
std::string StabilityCsvHeader();
std::string StabilityCsvRow(const StabilityRun& run);

// The summary: options, counts, r_i, μ_runs, σ_runs (null when undefined), success rate, and the
// mean / min / max ATE and Hedborg error over the counted successful runs.
nlohmann::json StabilitySummaryJson(const StabilityResult& result, const StabilityOptions& options);
// Writes JSON to `path` atomically (temporary file + rename); InputError if it cannot.
void WriteJsonFile(const std::string& path, const nlohmann::json& j);

// --- one run of the system for an experiment ---

struct SeededRunSpec {
  RunConfig config;                         // the input and options; the seed is set per run
  std::string runs_dir;                     // each seed writes <runs_dir>/seed_<s>/
  std::optional<eval::TrajectoryInput> gt;  // ground truth for ATE / Hedborg
  int depth_threads = 0;                    // > 0: overrides the depth update's thread count
  std::vector<system::Observer*> observers;  // also called with every frame (not owned)
};

// Ground truth from a trajectory file (TUM, KITTI, EuRoC csv by extension / columns).
eval::TrajectoryInput LoadGroundTruth(const std::string& path);

// How a run's trajectory is compared with the ground truth: time association (both carry the
// frames' first-row times), Sim(3) alignment (monocular scale), no RPE.
eval::EvalOptions RunEvalOptions();

// Runs the system with `seed` over the spec's dataset, evaluates, returns the row.
std::optional<StabilityRun> RunSeed(const SeededRunSpec& spec, uint64_t seed,
                                    const std::atomic<bool>* stop);
std::string SeedRunDir(const std::string& runs_dir, uint64_t seed);

}  // namespace rsslam::app
