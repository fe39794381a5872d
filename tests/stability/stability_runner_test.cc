// The stability bookkeeping of `rsslam stability` / `rsslam demo` with scripted run outcomes
// (no SLAM): eqs. 3.6–3.7, the CSV, the JSON summary, resuming, parallel jobs, interruption.
#include "stability_runner.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "demo_report.h"
#include "rsslam/util/error.h"
#include "support/test_paths.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

// A run whose outcome is scripted by seed: `outcome[seed]` true = no frame lost. Records which
// seeds ran. ATE is made up from the seed so rows can be told apart.
struct Script {
  std::vector<bool> outcome;
  std::mutex mutex;
  std::vector<uint64_t> ran;
  int sleep_ms = 0;
  // Set `stop` once this seed starts (simulates Ctrl-C during that run); -1: never.
  long long interrupt_at = -1;

  SeedRunner Runner() {
    return [this](uint64_t seed, const std::atomic<bool>* stop) -> std::optional<StabilityRun> {
      if (static_cast<long long>(seed) == interrupt_at) {
        const_cast<std::atomic<bool>*>(stop)->store(true);
        return std::nullopt;  // what RunSeed returns for an interrupted run
      }
      // Later seeds finish first when sleeping less: out-of-order completion with jobs > 1.
      if (sleep_ms > 0)
        std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms * (1 + (seed % 3 == 0))));
      if (seed >= outcome.size()) throw InputError("script", 0, "seed beyond the script");
      {
        std::lock_guard<std::mutex> lock(mutex);
        ran.push_back(seed);
      }
      StabilityRun r;
      r.success = outcome[seed];
      r.frames = 100;
      r.lost = r.success ? 0 : 7;
      r.tracked = r.frames - r.lost;
      r.wall_s = 1.5;
      r.frames_per_s = 66.5;
      r.ate_rmse_m = 0.01 * (seed + 1);
      r.hedborg_m2 = 0.001 * (seed + 1);
      r.hedborg_per_m = 0.0005 * (seed + 1);
      return r;
    };
  }
};

StabilityExperiment Experiment(const fs::path& dir, Script* script, int successes, int max_runs) {
  StabilityExperiment ex;
  ex.name = "scripted";
  ex.csv_path = (dir / "stability.csv").string();
  ex.options.successes = successes;
  ex.options.max_runs = max_runs;
  ex.run = script->Runner();
  return ex;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int CountLines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

TEST(StabilityRunner, ScriptedOutcomesGiveEquations36And37) {
  const fs::path dir = testing::ScratchDir("stability_eqs");
  Script script;
  // Seeds: F S F F S S | F ... → r = (2, 3, 1) for N = 3.
  script.outcome = {false, true, false, false, true, true, false, false};
  std::atomic<bool> stop{false};
  const auto results = RunStabilityExperiments({Experiment(dir, &script, 3, 8)}, 1, &stop);
  ASSERT_EQ(results.size(), 1u);
  const StabilityResult& r = results[0];
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.stats.successes, 3);
  EXPECT_EQ(r.stats.runs, 6);
  EXPECT_EQ(r.stats.runs_per_success, (std::vector<int>{2, 3, 1}));
  ASSERT_TRUE(r.stats.mean_runs && r.stats.std_runs);
  EXPECT_DOUBLE_EQ(*r.stats.mean_runs, 2.0);                         // (2+3+1)/3, eq. 3.6
  EXPECT_DOUBLE_EQ(*r.stats.std_runs, std::sqrt(2.0 / 3.0));         // √((0+1+1)/3), eq. 3.7
  EXPECT_EQ(script.ran, (std::vector<uint64_t>{0, 1, 2, 3, 4, 5}));  // stops at the N-th success

  // The CSV: header and one row per run, read back identically.
  const std::string csv = ReadText(dir / "stability.csv");
  EXPECT_EQ(CountLines(csv), 7);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), StabilityCsvHeader());
  const auto rows = ReadStabilityCsv((dir / "stability.csv").string());
  ASSERT_EQ(rows.size(), 6u);
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].seed, i);
    EXPECT_EQ(rows[i].success, script.outcome[i]);
    EXPECT_EQ(rows[i].lost, script.outcome[i] ? 0 : 7);
    ASSERT_TRUE(rows[i].ate_rmse_m);
    EXPECT_DOUBLE_EQ(*rows[i].ate_rmse_m, 0.01 * (i + 1));
  }

  const nlohmann::json j = StabilitySummaryJson(r, Experiment(dir, &script, 3, 8).options);
  EXPECT_EQ(j["successes"], 3);
  EXPECT_EQ(j["runs"], 6);
  EXPECT_DOUBLE_EQ(j["mean_runs"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["std_runs"].get<double>(), std::sqrt(2.0 / 3.0));
  EXPECT_DOUBLE_EQ(j["success_rate"].get<double>(), 0.5);
  // ATE over the successful runs (seeds 1, 4, 5): mean of 0.02, 0.05, 0.06.
  EXPECT_EQ(j["ate_rmse_m"]["n"], 3);
  EXPECT_NEAR(j["ate_rmse_m"]["mean"].get<double>(), 0.13 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(j["ate_rmse_m"]["max"].get<double>(), 0.06);
}

TEST(StabilityRunner, ZeroSuccessesWithinTheLimit) {
  const fs::path dir = testing::ScratchDir("stability_zero");
  Script script;
  script.outcome = std::vector<bool>(10, false);
  std::atomic<bool> stop{false};
  const auto r = RunStabilityExperiments({Experiment(dir, &script, 2, 4)}, 1, &stop)[0];
  EXPECT_TRUE(r.complete);
  EXPECT_EQ(r.stats.successes, 0);
  EXPECT_EQ(r.stats.runs, 4);
  EXPECT_EQ(r.stats.runs_after_last_success, 4);
  EXPECT_TRUE(r.stats.runs_per_success.empty());
  EXPECT_FALSE(r.stats.mean_runs);
  EXPECT_FALSE(r.stats.std_runs);
  EXPECT_EQ(script.ran.size(), 4u);
  const nlohmann::json j = StabilitySummaryJson(r, Experiment(dir, &script, 2, 4).options);
  EXPECT_TRUE(j["mean_runs"].is_null());
  EXPECT_TRUE(j["std_runs"].is_null());
  EXPECT_DOUBLE_EQ(j["success_rate"].get<double>(), 0.0);
  EXPECT_EQ(j["ate_rmse_m"]["n"], 0);
}

TEST(StabilityRunner, InterruptedWorkResumesFromTheCsv) {
  const fs::path dir = testing::ScratchDir("stability_resume");
  const std::vector<bool> outcome = {false, true, false, true, true, false};
  // Reference: uninterrupted.
  Script whole;
  whole.outcome = outcome;
  std::atomic<bool> stop{false};
  const fs::path ref_dir = dir / "ref";
  fs::create_directories(ref_dir);
  const auto ref = RunStabilityExperiments({Experiment(ref_dir, &whole, 3, 6)}, 1, &stop)[0];

  // Interrupted while seed 2 runs: seeds 0 and 1 are in the CSV, seed 2 is not.
  Script first;
  first.outcome = outcome;
  first.interrupt_at = 2;
  const auto part = RunStabilityExperiments({Experiment(dir, &first, 3, 6)}, 1, &stop)[0];
  EXPECT_TRUE(stop.load());
  EXPECT_FALSE(part.complete);
  EXPECT_EQ(part.counted.size(), 2u);
  EXPECT_EQ(ReadStabilityCsv((dir / "stability.csv").string()).size(), 2u);
  // A process killed in the middle of a write leaves a torn last line: dropped on resume.
  { std::ofstream(dir / "stability.csv", std::ios::app) << "2,0,10"; }

  stop = false;
  Script second;
  second.outcome = outcome;
  const auto rest = RunStabilityExperiments({Experiment(dir, &second, 3, 6)}, 1, &stop)[0];
  EXPECT_EQ(second.ran, (std::vector<uint64_t>{2, 3, 4}));  // only the missing seeds
  EXPECT_EQ(rest.resumed, 2);
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(rest.stats.runs_per_success, ref.stats.runs_per_success);
  EXPECT_EQ(rest.stats.runs_per_success, (std::vector<int>{2, 2, 1}));
  EXPECT_EQ(*rest.stats.mean_runs, *ref.stats.mean_runs);
  EXPECT_EQ(*rest.stats.std_runs, *ref.stats.std_runs);
  const std::string csv = ReadText(dir / "stability.csv");
  EXPECT_EQ(CountLines(csv), 6);  // header + 5 runs, the torn line gone
  EXPECT_EQ(csv.back(), '\n');

  // Resuming a finished experiment runs nothing.
  Script third;
  third.outcome = outcome;
  const auto again = RunStabilityExperiments({Experiment(dir, &third, 3, 6)}, 1, &stop)[0];
  EXPECT_TRUE(third.ran.empty());
  EXPECT_EQ(again.stats.runs_per_success, ref.stats.runs_per_success);
}

TEST(StabilityRunner, ParallelJobsGiveTheStatisticsOfSeedOrder) {
  const std::vector<bool> outcome = {false, true, true, false, false, true, true, true, true, true};
  std::atomic<bool> stop{false};
  Script serial;
  serial.outcome = outcome;
  const fs::path dir = testing::ScratchDir("stability_jobs");
  fs::create_directories(dir / "serial");
  fs::create_directories(dir / "parallel");
  const auto a = RunStabilityExperiments({Experiment(dir / "serial", &serial, 3, 10)}, 1, &stop)[0];
  Script parallel;
  parallel.outcome = outcome;
  parallel.sleep_ms = 5;
  const auto b =
      RunStabilityExperiments({Experiment(dir / "parallel", &parallel, 3, 10)}, 3, &stop)[0];
  EXPECT_EQ(a.stats.runs_per_success, (std::vector<int>{2, 1, 3}));
  EXPECT_EQ(b.stats.runs_per_success, a.stats.runs_per_success);
  EXPECT_EQ(b.stats.runs, 6);
  ASSERT_EQ(b.counted.size(), 6u);
  for (size_t i = 0; i < b.counted.size(); ++i) EXPECT_EQ(b.counted[i].seed, i);
  // Jobs may run ahead past the N-th success (seed 5), by fewer than 3 runs; those runs are in
  // the CSV, not in the statistics.
  const auto rows = ReadStabilityCsv((dir / "parallel" / "stability.csv").string());
  EXPECT_EQ(rows.size(), 6u + b.ignored.size());
  EXPECT_LE(b.ignored.size(), 2u);
  for (const StabilityRun& r : b.ignored) EXPECT_GT(r.seed, 5u);
}

TEST(StabilityRunner, SeveralExperimentsShareTheJobs) {
  const fs::path dir = testing::ScratchDir("stability_many");
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  Script sa, sb;
  sa.outcome = {true, true, true, true};
  sb.outcome = {false, false, true, false};
  std::atomic<bool> stop{false};
  const auto r = RunStabilityExperiments(
      {Experiment(dir / "a", &sa, 2, 4), Experiment(dir / "b", &sb, 1, 4)}, 2, &stop);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].stats.runs_per_success, (std::vector<int>{1, 1}));
  EXPECT_EQ(r[1].stats.runs_per_success, (std::vector<int>{3}));
  EXPECT_EQ(ReadStabilityCsv((dir / "a" / "stability.csv").string()).size(), sa.ran.size());
  EXPECT_EQ(ReadStabilityCsv((dir / "b" / "stability.csv").string()).size(), sb.ran.size());
  // Certainly needed runs go before speculative ones: experiment a needs exactly seeds 0 and 1
  // while b has certain work left, so a never runs ahead.
  EXPECT_EQ(sa.ran.size(), 2u);
}

TEST(StabilityRunner, InterruptionWithParallelJobsLeavesAConsistentCsv) {
  const fs::path dir = testing::ScratchDir("stability_interrupt_jobs");
  Script script;
  script.outcome = std::vector<bool>(20, false);
  script.sleep_ms = 3;
  script.interrupt_at = 6;
  std::atomic<bool> stop{false};
  const auto r = RunStabilityExperiments({Experiment(dir, &script, 5, 20)}, 2, &stop)[0];
  EXPECT_FALSE(r.complete);
  const auto rows = ReadStabilityCsv((dir / "stability.csv").string());  // parses: every line whole
  std::set<uint64_t> csv_seeds, ran(script.ran.begin(), script.ran.end());
  for (const StabilityRun& row : rows) csv_seeds.insert(row.seed);
  EXPECT_EQ(csv_seeds, ran);  // every finished run recorded, nothing else
  EXPECT_EQ(csv_seeds.count(6), 0u);
}

TEST(StabilityRunner, AFailingRunStopsTheOthersAndIsRethrown) {
  const fs::path dir = testing::ScratchDir("stability_error");
  Script script;
  script.outcome = {false, false};  // seed 2 throws "beyond the script"
  std::atomic<bool> stop{false};
  EXPECT_THROW(RunStabilityExperiments({Experiment(dir, &script, 1, 5)}, 2, &stop), InputError);
  EXPECT_TRUE(stop.load());
  EXPECT_EQ(ReadStabilityCsv((dir / "stability.csv").string()).size(), script.ran.size());
}

TEST(StabilityRunner, BadCsvIsAnInputErrorNamingTheLine) {
  const fs::path dir = testing::ScratchDir("stability_bad_csv");
  const fs::path p = dir / "stability.csv";
  auto expect_error = [&](const std::string& text, const std::string& fragment) {
    std::ofstream(p) << text;
    try {
      ReadStabilityCsv(p.string());
      ADD_FAILURE() << "no error for: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  const std::string h = StabilityCsvHeader() + "\n";
  expect_error("seed,ok\n", ":1");
  expect_error(h + "0,1,10,10,0,0,0,2,1.5,6.6,,,\n0,1,10,10,0,0,0,2,1.5,6.6,,,\n", ":3");
  expect_error(h + "0,1,10,10,0,0,0,2,1.5\n", ":2");
  expect_error(h + "0,1,10,10,3,0,0,2,1.5,6.6,,,\n", "success");
  expect_error(h + "0,yes,10,10,0,0,0,2,1.5,6.6,,,\n", ":2");
  StabilityOptions o;
  o.successes = 5;
  o.max_runs = 3;
  EXPECT_THROW(o.Check(), InputError);
}

// What collect computes from a plan's finished runs: the runner's rule on whatever finished.
TEST(StabilityRunner, FinishedRunsWithAGapCountUpToTheMissingSeed) {
  auto run = [](uint64_t seed, bool ok) {
    StabilityRun r;
    r.seed = seed;
    r.success = ok;
    r.frames = 10;
    r.lost = ok ? 0 : 2;
    return r;
  };
  StabilityOptions o;
  o.successes = 2;
  o.max_runs = 6;
  // Seeds 0 (lost), 2 (ok), 3 (ok), 5 (ok) finished; 1 and 4 are missing.
  std::map<uint64_t, StabilityRun> done = {
      {0, run(0, false)}, {2, run(2, true)}, {3, run(3, true)}, {5, run(5, true)}};
  // The 2nd success among the finished is seed 3: seeds 4 and 5 can never count, 1 must run.
  EXPECT_EQ(NeededSeedEnd(done, o), 4u);
  StabilityResult r = StabilityFromRuns(done, o);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.missing, std::vector<uint64_t>{1});
  ASSERT_EQ(r.counted.size(), 1u);  // seed 0 only: eq. 3.6 needs the runs in seed order
  EXPECT_EQ(r.stats.runs, 1);
  EXPECT_EQ(r.stats.successes, 0);
  EXPECT_EQ(r.ignored.size(), 3u);
  // Seed 1 arrives lost: r = (3, 1) over seeds 0..3, seed 5 past the end is not counted.
  done[1] = run(1, false);
  r = StabilityFromRuns(done, o);
  EXPECT_TRUE(r.complete);
  EXPECT_TRUE(r.missing.empty());
  EXPECT_EQ(r.stats.runs_per_success, (std::vector<int>{3, 1}));
  EXPECT_EQ(r.counted.size(), 4u);
  EXPECT_EQ(r.ignored.size(), 1u);
}

// The CSV keeps every double exactly: a result read back equals the one written.
TEST(StabilityRunner, CsvRowsReadBackAsTheSameDoubles) {
  const fs::path dir = testing::ScratchDir("stability_exact_csv");
  StabilityRun r;
  r.seed = 3;
  r.success = true;
  r.frames = r.tracked = 30;
  r.wall_s = 1.0 / 3.0;
  r.frames_per_s = 90.00000000000001;
  r.ate_rmse_m = 0.1 + 0.2;  // 0.30000000000000004
  r.hedborg_m2 = 1e-7 / 3.0;
  r.hedborg_per_m = 0.25;
  std::ofstream(dir / "stability.csv") << StabilityCsvHeader() << "\n"
                                       << StabilityCsvRow(r) << "\n";
  const std::vector<StabilityRun> back = ReadStabilityCsv((dir / "stability.csv").string());
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].wall_s, r.wall_s);
  EXPECT_EQ(back[0].frames_per_s, r.frames_per_s);
  EXPECT_EQ(*back[0].ate_rmse_m, *r.ate_rmse_m);
  EXPECT_EQ(*back[0].hedborg_m2, *r.hedborg_m2);
  EXPECT_EQ(*back[0].hedborg_per_m, *r.hedborg_per_m);
  EXPECT_NE(StabilityCsvRow(r).find(",0.25"), std::string::npos);  // short where exact
}

TEST(DemoReport, TableHasEverySetupTheSystemCanRun) {
  std::vector<std::string> skipped;
  const std::vector<DemoSetup> setups = DemoSetups(/*with_gs=*/true, &skipped);
  EXPECT_EQ(setups.size() + skipped.size(), AllDemoSetups().size());
  std::vector<DemoRow> rows;
  for (const DemoSetup& s : setups) {
    DemoRow r;
    r.setup = s.name;
    r.ate_rmse_m = 0.0123;
    r.stability = eval::ComputeStability({1, 3});
    rows.push_back(r);
  }
  const std::string text = DemoTableText(rows), md = DemoTableMarkdown(rows);
  for (const DemoSetup& s : setups) {
    EXPECT_NE(text.find(s.name), std::string::npos);
    EXPECT_NE(md.find("| " + s.name + " |"), std::string::npos);
  }
  EXPECT_NE(text.find("2.00 +- 1.00"), std::string::npos) << text;  // μ = 2, σ = 1
  EXPECT_EQ(DemoSetups(false, nullptr).front().sequence, "rs");
  EXPECT_EQ(SetupSlug("RS/rectify-rotation"), "rs-rectify-rotation");
  const nlohmann::json j = DemoTableJson(rows);
  ASSERT_EQ(j.size(), setups.size());
  EXPECT_DOUBLE_EQ(j[0]["stability"]["mean_runs"].get<double>(), 2.0);
}

}  // namespace
}  // namespace rsslam::app
