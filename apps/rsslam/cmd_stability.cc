// rsslam stability: tracking stability by repeated runs (thesis §3.2, eqs. 3.6–3.7). Runs the
// system on one dataset with seeds 0, 1, 2, … until --successes runs tracked every frame (or
// --max-runs runs were made) and prints r_i, μ_runs, σ_runs, the success rate and, with --gt,
// each run's ATE and Hedborg error. Writes into --out:
//   stability.csv   one row per finished run (appended as runs finish; resumed from)
//   stability.json  the summary
//   setup.json      what the runs were made with (a resume with other settings is refused)
//   runs/seed_NNNN/ each run's trajectory.txt, summary.json, …
//   report/         the interactive report of the counted runs (rsslam view)
// At cluster scale (stability_plan.h, docs/scale-out.md): --plan DIR writes the runs as jobs
// (several --dataset, --rolling-shutter and --readout values make a sweep), --job SEED is one of
// them, --collect DIR gathers the finished ones into the same files.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <set>

#include "commands.h"
#include "demo_report.h"
#include "interrupt.h"
#include "option_table.h"
#include "report_pages.h"
#include "rsslam/system/observer.h"
#include "rsslam/util/error.h"
#include "stability_plan.h"
#include "stability_runner.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

// The flags that may take several values with --plan (a sweep: every combination is a setup).
const std::vector<std::string> kSweepFlags = {"--dataset", "--rolling-shutter", "--readout"};

struct StabilityFlags {
  std::unique_ptr<OptionFlags> options;
  std::string config, out;
  std::vector<std::string> gt;  // one, or one per --dataset of a sweep
  StabilityOptions stability;
  int jobs = 1;
  std::string plan, collect;
  int64_t job = -1;  // a seed of a planned experiment
};

std::string Fixed(const std::optional<double>& v, const char* format) {
  if (!v) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, *v);
  return buf;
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

void PrintOutcome(const StabilityResult& res, const nlohmann::json& summary, bool with_gt) {
  const eval::StabilityStats& s = res.stats;
  std::printf("%s: %d successes in %d runs", res.complete ? "done" : "interrupted, so far",
              s.successes, s.runs);
  if (s.runs > 0) std::printf(" (success rate %.1f %%)", 100.0 * s.successes / s.runs);
  std::printf("\n  r_i:");
  for (int r : s.runs_per_success) std::printf(" %d", r);
  if (s.runs_after_last_success > 0)
    std::printf("  (+%d failed runs after the last success)", s.runs_after_last_success);
  std::printf("\n  mu_runs %s  sigma_runs %s   (eqs. 3.6-3.7; undefined without a success)\n",
              Fixed(s.mean_runs, "%.3f").c_str(), Fixed(s.std_runs, "%.3f").c_str());
  if (with_gt) {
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
}

// The dataset and ground truth of a run (not a sweep: one value each).
RunConfig SingleConfig(const StabilityFlags& f) {
  for (const std::string& flag : kSweepFlags) {
    if (f.options->Values(flag).size() > 1) {
      throw InputError("", 0, "several " + flag + " values make a sweep: plan it with --plan DIR");
    }
  }
  if (f.gt.size() > 1) throw InputError("", 0, "several --gt only with several --dataset (--plan)");
  const RunConfig config = f.options->Config(f.config);
  if (config.input.dataset.empty())
    throw InputError("", 0, "--dataset is required (or input.dataset in --config)");
  if (f.out.empty()) throw InputError("", 0, "--out is required (or --plan DIR, --collect DIR)");
  return config;
}

// `shared_cores`: the run shares the cores with other runs, one depth thread (the result does not
// depend on it).
SeededRunSpec MakeSpec(const StabilityFlags& f, const RunConfig& config, bool shared_cores) {
  SeededRunSpec spec;
  spec.config = config;
  spec.runs_dir = (fs::path(f.out) / "runs").string();
  if (!f.gt.empty()) spec.gt = LoadGroundTruth(f.gt.front());
  if (shared_cores) spec.depth_threads = 1;
  std::error_code ec;
  fs::create_directories(spec.runs_dir, ec);
  if (ec) throw InputError(f.out, 0, "cannot create output folder (" + ec.message() + ")");
  return spec;
}

int RunLocal(const StabilityFlags& f) {
  if (f.jobs < 1) throw InputError("", 0, "--jobs must be >= 1");
  const RunConfig config = SingleConfig(f);
  const fs::path out(f.out);
  const SeededRunSpec spec = MakeSpec(f, config, f.jobs > 1);
  const nlohmann::json setup = SetupJson(config, f.stability);
  CheckSetupFile(out.string(), setup, /*must_exist=*/false);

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
      f.stability.successes, f.stability.max_runs,
      static_cast<unsigned long long>(f.stability.first_seed), f.jobs, f.jobs == 1 ? "" : "s");
  if (!previous.empty()) {
    std::printf("resuming: %zu finished runs read from %s\n", previous.size(), ex.csv_path.c_str());
    for (const StabilityRun& r : previous) PrintRun(r);
  }
  std::atomic<bool>* interrupt = InterruptFlag();
  const std::vector<StabilityResult> results = RunStabilityExperiments(
      {ex}, f.jobs, interrupt,
      [](const StabilityExperiment&, const StabilityRun& r) { PrintRun(r); });
  const StabilityResult& res = results.front();

  nlohmann::json summary = StabilitySummaryJson(res, f.stability);
  summary["setup"] = setup;
  summary["ground_truth"] = f.gt.empty() ? std::string() : f.gt.front();
  WriteJsonFile((out / "stability.json").string(), summary);
  PrintOutcome(res, summary, spec.gt.has_value());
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

// Fault injection for trying a launcher setup (docs/scale-out.md): with
// RSSLAM_FAULT_KILL_AFTER_FRAMES=K in its environment a job kills itself (SIGKILL) after its
// K-th frame, as a pre-empted or crashed task dies: partial run outputs, no result file.
class KillAfterFrames : public system::Observer {
 public:
  explicit KillAfterFrames(long frames) : frames_(frames) {}
  void OnFrame(const system::FrameResult&) override {
    if (++seen_ >= frames_) std::raise(SIGKILL);
  }

 private:
  long frames_, seen_ = 0;
};

// One run of a planned experiment: the run a local experiment makes for this seed, its row
// written whole into results/ (stability_plan.h).
int RunJob(const StabilityFlags& f) {
  const RunConfig config = SingleConfig(f);
  const uint64_t seed = static_cast<uint64_t>(f.job);
  const StabilityOptions& o = f.stability;
  if (seed < o.first_seed || seed >= o.first_seed + static_cast<uint64_t>(o.max_runs))
    throw InputError("", 0, "--job " + std::to_string(seed) + " is not a seed of the experiment");
  CheckSetupFile(f.out, SetupJson(config, o), /*must_exist=*/true);
  const std::string result = RunResultPath(f.out, seed);
  if (fs::exists(result)) {
    std::printf("seed %llu: already done (%s)\n", static_cast<unsigned long long>(seed),
                result.c_str());
    return 0;
  }
  // Runs finish, never vanish: once N successes lie below this seed it can never be counted.
  if (seed >= NeededSeedEnd(ReadRunResults(f.out), o)) {
    std::printf("seed %llu: not needed, %d successes before it (eq. 3.6)\n",
                static_cast<unsigned long long>(seed), o.successes);
    return 0;
  }
  // A job shares its node with others, as the runs of a local --jobs J > 1 do.
  SeededRunSpec spec = MakeSpec(f, config, /*shared_cores=*/true);
  std::error_code ec;
  fs::remove_all(SeedRunDir(spec.runs_dir, seed), ec);  // a killed attempt's partial outputs
  std::unique_ptr<KillAfterFrames> fault;
  if (const char* k = std::getenv("RSSLAM_FAULT_KILL_AFTER_FRAMES")) {
    fault = std::make_unique<KillAfterFrames>(std::atol(k));
    spec.observers.push_back(fault.get());
  }
  const std::optional<StabilityRun> run = RunSeed(spec, seed, InterruptFlag());
  if (!run) {
    std::printf("seed %llu: interrupted, no result written\n",
                static_cast<unsigned long long>(seed));
    return 130;
  }
  WriteRunResult(result, *run);
  std::printf("%s", fs::path(f.out).filename().c_str());  // which setup, in a launcher's log
  PrintRun(*run);
  return 0;
}

// Every combination of the sweep flags' values (a flag not given keeps the config's value).
std::vector<std::map<std::string, std::string>> SweepChoices(const OptionFlags& options) {
  std::vector<std::map<std::string, std::string>> choices = {{}};
  for (const std::string& flag : kSweepFlags) {
    const std::vector<std::string> values = options.Values(flag);
    if (values.empty()) continue;
    std::vector<std::map<std::string, std::string>> next;
    for (const auto& c : choices) {
      for (const std::string& v : values) {
        next.push_back(c);
        next.back()[flag] = v;
      }
    }
    choices = next;
  }
  return choices;
}

// "seq/rs rectify readout 0.03": the dataset's last two folders, the mode and a given readout.
std::string SetupName(const RunConfig& config, bool readout_given) {
  const fs::path d = fs::absolute(config.input.dataset).lexically_normal();
  std::string name = (d.parent_path().filename() / d.filename()).string() + " " +
                     system::ToString(config.system.rolling_shutter.mode);
  if (readout_given) {
    char r[32];
    std::snprintf(r, sizeof(r), " readout %g", config.input.readout_s);
    name += r;
  }
  return name;
}

int RunPlan(const StabilityFlags& f) {
  const std::vector<std::string> datasets = f.options->Values("--dataset");
  if (f.gt.size() > 1 && f.gt.size() != datasets.size()) {
    throw InputError("", 0,
                     "--gt: expected one ground truth per --dataset (" +
                         std::to_string(datasets.size()) + "), found " +
                         std::to_string(f.gt.size()));
  }
  Plan plan;
  plan.stability = f.stability;
  plan.title = "rsslam stability";
  std::set<std::string> slugs;
  for (const auto& choice : SweepChoices(*f.options)) {
    PlannedSetup s;
    s.config = f.options->Config(f.config, choice);
    if (s.config.input.dataset.empty())
      throw InputError("", 0, "--dataset is required (or input.dataset in --config)");
    const auto d = choice.find("--dataset");
    const size_t index =
        d == choice.end()
            ? 0
            : std::find(datasets.begin(), datasets.end(), d->second) - datasets.begin();
    if (!f.gt.empty()) s.gt = f.gt[f.gt.size() == 1 ? 0 : index];
    s.name = SetupName(s.config, choice.count("--readout") > 0);
    s.slug = SetupSlug(s.name);
    for (int k = 2; !slugs.insert(s.slug).second; ++k)
      s.slug = SetupSlug(s.name) + "-" + std::to_string(k);
    plan.setups.push_back(s);
  }
  WritePlan(f.plan, plan);
  return 0;
}

int RunStability(const StabilityFlags& f) {
  f.stability.Check();
  const int modes = !f.plan.empty() + !f.collect.empty() + (f.job >= 0);
  if (modes > 1) throw InputError("", 0, "--plan, --collect and --job exclude each other");
  if (!f.collect.empty()) {
    if (!f.out.empty()) throw InputError("", 0, "--collect reads the plan's folders: no --out");
    return CollectPlan(f.collect) ? 0 : 4;
  }
  if (!f.plan.empty()) {
    if (!f.out.empty()) throw InputError("", 0, "--plan DIR is the output folder: no --out");
    return RunPlan(f);
  }
  return f.job >= 0 ? RunJob(f) : RunLocal(f);
}

}  // namespace

void AddStabilityCommand(CLI::App& app, Action* action) {
  auto f = std::make_shared<StabilityFlags>();
  CLI::App* sub = app.add_subcommand(
      "stability", "Repeat runs with seeds 0, 1, … and measure tracking stability (eqs. 3.6-3.7)");
  f->options = std::make_unique<OptionFlags>(sub, std::vector<std::string>{"--seed"},
                                             std::vector<std::string>{}, kSweepFlags);
  sub->add_option("--config", f->config, "Options from a YAML file or a run's summary.json");
  sub->add_option("--gt", f->gt,
                  "Ground-truth trajectory (TUM, KITTI or EuRoC csv): per-run ATE "
                  "and Hedborg error (a sweep: one per --dataset)")
      ->delimiter(',');
  sub->add_option("--out", f->out,
                  "Output folder (stability.csv, stability.json, runs/); an unfinished "
                  "experiment in it is resumed");
  sub->add_option("--successes", f->stability.successes, "N: successful runs wanted")
      ->capture_default_str();
  sub->add_option("--max-runs", f->stability.max_runs, "Give up after this many runs")
      ->capture_default_str();
  sub->add_option("--first-seed", f->stability.first_seed, "Seed of the first run")
      ->capture_default_str();
  sub->add_option("--jobs", f->jobs, "Runs at once (threads, each with its own system)")
      ->capture_default_str();
  sub->add_option("--plan", f->plan,
                  "Write the runs (--max-runs seeds per setup) as jobs for GNU parallel or "
                  "Slurm into this folder, without running them; several --dataset, "
                  "--rolling-shutter or --readout values make a sweep (docs/scale-out.md)");
  sub->add_option("--collect", f->collect,
                  "Gather the finished jobs of a plan into its results (safe to repeat)");
  sub->add_option("--job", f->job, "Make one run of a plan: this seed (a line of its jobs.txt)");
  sub->callback([f, action] { *action = [f] { return RunStability(*f); }; });
}

}  // namespace rsslam::app
