// rsslam stability: tracking stability by repeated runs (thesis §3.2, eqs. 3.6–3.7). Runs the
// system on one dataset with seeds 0, 1, 2, … until --successes runs tracked every frame (or
// --max-runs runs were made) and prints r_i, μ_runs, σ_runs, the success rate and, with --gt,
// each run's ATE and Hedborg error. Writes into --out:
//   stability.csv   one row per finished run (appended as runs finish; resumed from)
//   stability.json  the summary
//   setup.json      what the runs were made with (a resume with other settings is refused)
//   runs/seed_NNNN/ each run's trajectory.txt, summary.json, …
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>

#include "commands.h"
#include "interrupt.h"
#include "report_pages.h"
#include "rsslam/util/error.h"
#include "stability_runner.h"
#include "system_flags.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

struct StabilityFlags {
  RunRequest request;
  SystemFlags system;
  DatasetFlags data;
  StabilityOptions stability;
  std::string gt;
  int jobs = 1;
};

std::string Fixed(const std::optional<double>& v, const char* format) {
  if (!v) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, *v);
  return buf;
}

nlohmann::json SetupJson(const StabilityFlags& f) {
  nlohmann::json j = {{"dataset", fs::absolute(f.request.dataset).lexically_normal().string()},
                      {"calibration", f.request.calibration},
                      {"rolling_shutter", f.system.rolling_shutter},
                      {"rs_motion", f.system.rs_motion},
                      {"rs_iterations", f.system.rs_iterations},
                      {"rs_depth", f.system.rs_depth},
                      {"rs_relocalise", f.system.rs_relocalise},
                      {"affine", f.system.affine},
                      {"readout_s", f.data.readout_s},
                      {"start", f.data.start},
                      {"max_frames", f.data.max_frames},
                      {"first_seed", f.stability.first_seed},
                      // Always written: a folder made before the two-pass bootstrap (no key)
                      // holds runs of another start and does not resume.
                      {"bootstrap_replay", f.system.bootstrap_replay}};
  // Only in aware mode, so that folders of the other modes written before these options resume.
  if (f.system.rolling_shutter == "aware") {
    j["rs_aware_prior_v"] = f.system.rs_aware_prior_v;
    j["rs_aware_prior_w"] = f.system.rs_aware_prior_w;
    // An aware folder written before this option (the rectified search, no key) does not
    // resume: its runs would mix with another depth update.
    j["rs_aware_depth"] = f.system.rs_aware_depth;
    j["rs_aware_motion_prior_v"] = f.system.rs_aware_motion_prior_v;
    j["rs_aware_motion_prior_w"] = f.system.rs_aware_motion_prior_w;
    j["rs_aware_motion_window"] = f.system.rs_aware_motion_window;
    j["rs_aware_rectify_depth"] = f.system.rs_aware_rectify_depth;
    // Only when not the default, so that aware folders written before this option resume.
    if (f.system.rs_aware_keyframe != "rectified") {
      j["rs_aware_keyframe"] = f.system.rs_aware_keyframe;
    }
    if (f.system.rs_raw_keyframe_velocity_dt != 0.0) {
      j["rs_raw_keyframe_velocity_dt"] = f.system.rs_raw_keyframe_velocity_dt;
    }
    // Written only when used, so that aware folders written before these options resume.
    if (f.system.rs_aware_motion_trend > 0) {
      j["rs_aware_motion_trend"] = f.system.rs_aware_motion_trend;
      j["rs_aware_motion_trend_window"] = f.system.rs_aware_motion_trend_window;
      if (f.system.rs_aware_motion_trend_fit_window > 0) {
        j["rs_aware_motion_trend_fit_window"] = f.system.rs_aware_motion_trend_fit_window;
        j["rs_aware_motion_trend_fit_max_rms"] = f.system.rs_aware_motion_trend_fit_max_rms;
        j["rs_aware_motion_trend_fit_target"] = f.system.rs_aware_motion_trend_fit_target;
      }
    }
    if (f.system.rs_aware_motion_huber_v > 0 || f.system.rs_aware_motion_huber_w > 0) {
      j["rs_aware_motion_huber_v"] = f.system.rs_aware_motion_huber_v;
      j["rs_aware_motion_huber_w"] = f.system.rs_aware_motion_huber_w;
    }
  }
  return j;
}

// A resume must continue the same experiment: runs made with other settings would be mixed.
void CheckOrWriteSetup(const fs::path& out, const nlohmann::json& setup) {
  const fs::path path = out / "setup.json";
  const bool has_runs = !ReadStabilityCsv((out / "stability.csv").string()).empty();
  if (has_runs && fs::exists(path)) {
    std::ifstream in(path);
    nlohmann::json old;
    try {
      old = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(path.string(), 0, std::string("not valid JSON: ") + e.what());
    }
    for (const auto& [key, value] : setup.items()) {
      if (!old.contains(key) || old[key] != value) {
        throw InputError(path.string(), 0,
                         "the runs in this folder were made with " + key + " = " +
                             (old.contains(key) ? old[key].dump() : "(unset)") + ", not " +
                             value.dump() + "; use another --out to start a new experiment");
      }
    }
    return;
  }
  WriteJsonFile(path.string(), setup);
}

void PrintRun(const StabilityRun& r) {
  std::printf(
      "  seed %4llu: %-5s %5lld frames, lost %4lld, reinit %lld, ATE %s m, Hedborg %s m2 "
      "(%s /m), %.1f frames/s\n",
      static_cast<unsigned long long>(r.seed), r.success ? "ok" : "LOST",
      static_cast<long long>(r.frames), static_cast<long long>(r.lost),
      static_cast<long long>(r.reinitialisations), Fixed(r.ate_rmse_m, "%.4f").c_str(),
      Fixed(r.hedborg_m2, "%.5f").c_str(), Fixed(r.hedborg_per_m, "%.5f").c_str(), r.frames_per_s);
  std::fflush(stdout);
}

int RunStability(const StabilityFlags& f) {
  f.stability.Check();
  if (f.jobs < 1) throw InputError("", 0, "--jobs must be >= 1");
  const fs::path out(f.request.out_dir);
  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  if (ec) throw InputError(out.string(), 0, "cannot create output folder (" + ec.message() + ")");

  SeededRunSpec spec;
  spec.request = f.request;
  ApplyDatasetFlags(f.data, &spec.request);
  spec.system = f.system;
  ToSystemOptions(f.system, 0).rolling_shutter.Check();  // a bad mode fails before any run
  spec.runs_dir = (out / "runs").string();
  if (!f.gt.empty()) spec.gt = LoadGroundTruth(f.gt);
  // J runs share the cores: one depth thread each (the result does not depend on it).
  if (f.jobs > 1) spec.depth_threads = 1;
  CheckOrWriteSetup(out, SetupJson(f));

  StabilityExperiment ex;
  ex.name = f.request.dataset;
  ex.csv_path = (out / "stability.csv").string();
  ex.options = f.stability;
  ex.run = [spec](uint64_t seed, const std::atomic<bool>* stop) {
    return RunSeed(spec, seed, stop);
  };

  const auto previous = ReadStabilityCsv(ex.csv_path);
  std::printf(
      "stability of %s, rolling shutter %s: %d successes wanted, at most %d runs from "
      "seed %llu, %d job%s\n",
      f.request.dataset.c_str(), f.system.rolling_shutter.c_str(), f.stability.successes,
      f.stability.max_runs, static_cast<unsigned long long>(f.stability.first_seed), f.jobs,
      f.jobs == 1 ? "" : "s");
  if (!previous.empty()) {
    std::printf("resuming: %zu finished runs read from %s\n", previous.size(), ex.csv_path.c_str());
    for (const StabilityRun& r : previous) PrintRun(r);
  }
  std::atomic<bool>* interrupt = InterruptFlag();
  const std::vector<StabilityResult> results = RunStabilityExperiments(
      {ex}, f.jobs, interrupt,
      [](const StabilityExperiment&, const StabilityRun& r) { PrintRun(r); });
  const StabilityResult& res = results.front();
  const eval::StabilityStats& s = res.stats;

  nlohmann::json summary = StabilitySummaryJson(res, f.stability);
  summary["setup"] = SetupJson(f);
  summary["ground_truth"] = f.gt;
  WriteJsonFile((out / "stability.json").string(), summary);

  std::printf("%s: %d successes in %d runs", res.complete ? "done" : "interrupted, so far",
              s.successes, s.runs);
  if (s.runs > 0) std::printf(" (success rate %.1f %%)", 100.0 * s.successes / s.runs);
  std::printf("\n  r_i:");
  for (int r : s.runs_per_success) std::printf(" %d", r);
  if (s.runs_after_last_success > 0)
    std::printf("  (+%d failed runs after the last success)", s.runs_after_last_success);
  std::printf("\n  mu_runs %s  sigma_runs %s   (eqs. 3.6-3.7; undefined without a success)\n",
              Fixed(s.mean_runs, "%.3f").c_str(), Fixed(s.std_runs, "%.3f").c_str());
  if (spec.gt) {
    const auto& ate = summary["ate_rmse_m"];
    const auto& hed = summary["hedborg_per_m"];
    if (ate["n"].get<int>() > 0) {
      std::printf(
          "  successful runs: ATE rmse mean %.4f m (min %.4f, max %.4f); Hedborg per "
          "length mean %.5f m\n",
          ate["mean"].get<double>(), ate["min"].get<double>(), ate["max"].get<double>(),
          hed["n"].get<int>() > 0 ? hed["mean"].get<double>() : NAN);
    }
  }
  if (!res.ignored.empty()) {
    std::printf("  %zu finished run%s past the last needed seed not counted (kept in the CSV)\n",
                res.ignored.size(), res.ignored.size() == 1 ? "" : "s");
  }
  WriteStabilityViewReport((out / "report").string(), spec.runs_dir, res, spec.gt,
                           "rsslam stability " + f.request.dataset);
  std::printf("outputs in %s (stability.csv, stability.json, runs/, report/index.html)\n",
              out.string().c_str());
  if (!res.complete) {
    std::printf("run the same command again to resume\n");
    return 130;
  }
  return 0;
}

}  // namespace

void AddStabilityCommand(CLI::App& app, Action* action) {
  auto f = std::make_shared<StabilityFlags>();
  CLI::App* sub = app.add_subcommand(
      "stability", "Repeat runs with seeds 0, 1, … and measure tracking stability (eqs. 3.6-3.7)");
  sub->add_option("--dataset", f->request.dataset, "Dataset folder or video (as for run)")
      ->required();
  sub->add_option("--calib", f->request.calibration,
                  "Calibration file; default: the dataset's own");
  sub->add_option("--gt", f->gt,
                  "Ground-truth trajectory (TUM, KITTI or EuRoC csv): per-run ATE "
                  "and Hedborg error");
  sub->add_option("--out", f->request.out_dir,
                  "Output folder (stability.csv, stability.json, runs/); an unfinished "
                  "experiment in it is resumed")
      ->required();
  sub->add_option("--successes", f->stability.successes, "N: successful runs wanted")
      ->capture_default_str();
  sub->add_option("--max-runs", f->stability.max_runs, "Give up after this many runs")
      ->capture_default_str();
  sub->add_option("--first-seed", f->stability.first_seed, "Seed of the first run")
      ->capture_default_str();
  sub->add_option("--jobs", f->jobs, "Runs at once (threads, each with its own system)")
      ->capture_default_str();
  AddSystemFlags(sub, &f->system);
  AddDatasetFlags(sub, &f->data, &f->request);
  sub->callback([f, action] { *action = [f] { return RunStability(*f); }; });
}

}  // namespace rsslam::app
