// rsslam stability: tracking stability by repeated runs (thesis §3.2, eqs. 3.6–3.7). Runs the
// system on one dataset with seeds 0, 1, 2, … until --successes runs tracked every frame (or
// --max-runs runs were made) and prints r_i, μ_runs, σ_runs, the success rate and, with --gt,
// each run's ATE and Hedborg error. Writes into --out:
//   stability.csv   one row per finished run (appended as runs finish; resumed from)
//   stability.json  the summary
//   setup.json      what the runs were made with (a resume with other settings is refused)
//   runs/seed_NNNN/ each run's trajectory.txt, summary.json, …
//   report/         the interactive report of the counted runs (rsslam view)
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
#include "option_table.h"
#include "stability_runner.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

struct StabilityFlags {
  std::unique_ptr<OptionFlags> options;
  std::string config, out, gt;
  StabilityOptions stability;
  int jobs = 1;
};

std::string Fixed(const std::optional<double>& v, const char* format) {
  if (!v) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, *v);
  return buf;
}

// What the runs are made with: every option but the seed, which the experiment chooses.
nlohmann::json SetupJson(const RunConfig& config, const StabilityOptions& stability) {
  nlohmann::json j = ConfigToJson(config);
  j.erase("seed");
  j["input"]["dataset"] = fs::absolute(config.input.dataset).lexically_normal().string();
  j["first_seed"] = stability.first_seed;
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
    const std::string key = FirstDifference(old, setup);
    if (!key.empty()) {
      throw InputError(path.string(), 0,
                       "the runs in this folder were made with another value of option " + key +
                           "; use another --out to start a new experiment");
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
  const RunConfig config = f.options->Config(f.config);
  if (config.input.dataset.empty())
    throw InputError("", 0, "--dataset is required (or input.dataset in --config)");
  const fs::path out(f.out);
  std::error_code ec;
  fs::create_directories(out / "runs", ec);
  if (ec) throw InputError(out.string(), 0, "cannot create output folder (" + ec.message() + ")");

  SeededRunSpec spec;
  spec.config = config;
  spec.runs_dir = (out / "runs").string();
  if (!f.gt.empty()) spec.gt = LoadGroundTruth(f.gt);
  // J runs share the cores: one depth thread each (the result does not depend on it).
  if (f.jobs > 1) spec.depth_threads = 1;
  const nlohmann::json setup = SetupJson(config, f.stability);
  CheckOrWriteSetup(out, setup);

  StabilityExperiment ex;
  ex.name = config.input.dataset;
  ex.csv_path = (out / "stability.csv").string();
  ex.options = f.stability;
  ex.run = [spec](uint64_t seed, const std::atomic<bool>* stop) {
    return RunSeed(spec, seed, stop);
  };

  const auto previous = ReadStabilityCsv(ex.csv_path);
  std::printf(
      "stability of %s, rolling shutter %s: %d successes wanted, at most %d runs from "
      "seed %llu, %d job%s\n",
      config.input.dataset.c_str(), system::ToString(config.system.rolling_shutter.mode),
      f.stability.successes,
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
  summary["setup"] = setup;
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
                           "rsslam stability " + config.input.dataset);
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
  f->options = std::make_unique<OptionFlags>(sub, std::vector<std::string>{"--seed"});
  sub->add_option("--config", f->config, "Options from a YAML file or a run's summary.json");
  sub->add_option("--gt", f->gt,
                  "Ground-truth trajectory (TUM, KITTI or EuRoC csv): per-run ATE "
                  "and Hedborg error");
  sub->add_option("--out", f->out,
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
  sub->callback([f, action] { *action = [f] { return RunStability(*f); }; });
}

}  // namespace rsslam::app
