// Planned experiments end to end (docs/scale-out.md) on a short simulated sequence: a plan run
// by GNU parallel, and by a one-node Slurm (scripts/slurm-local.sh), collects to the numbers of a
// local `rsslam stability --jobs 2` on the same setups, run for run; a task killed midway is
// reported missing until its line of jobs.txt runs again; a sweep has one row per setup; the
// demo's plan makes the demo's runs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using testing::ReadJson;
using testing::ReadText;
using testing::RunCli;

constexpr int kFrames = 30;
// The runs' own seeds 0..3 of each setup; a success is a run without a lost frame.
constexpr const char* kExperiment = " --successes 3 --max-runs 4";
// The line of jobs.txt (1-based) killed midway: setup 2 (rectify), seed 1 — needed whatever the
// outcomes (3 successes need at least seeds 0..2), and not the run the plan measured (line 1).
constexpr int kKilledLine = 4;
constexpr int kKillAfterFrames = 10;

// Runs a shell command; its exit code, everything it printed in `*out`.
int Shell(const std::string& cmd, std::string* out) {
  out->clear();
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  size_t n = 0;
  while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out->append(buf, n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool Have(const std::string& tool) {
  std::string out;
  return Shell("command -v " + tool + " >/dev/null", &out) == 0;
}

std::vector<std::string> Lines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

void WriteLines(const fs::path& path, const std::vector<std::string>& lines) {
  std::ofstream out(path);
  for (const std::string& l : lines) out << l << "\n";
}

class ScaleOutTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::ScratchDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::string log;
    ASSERT_EQ(
        RunCli("simulate --texture procedural --preset slow --frames " + std::to_string(kFrames) +
                   " --seed 3 --quiet --out " + (dir_ / "seq").string(),
               &log),
        0)
        << log;
    data_ = " --dataset " + (dir_ / "seq" / "rs").string() + " --gt " +
            (dir_ / "seq" / "rs" / "groundtruth.txt").string();
  }

  // `rsslam stability --jobs 2` for one mode: the reference.
  nlohmann::json Local(const std::string& mode) {
    std::string log;
    const fs::path out = dir_ / ("local-" + mode);
    EXPECT_EQ(RunCli("stability" + data_ + kExperiment + " --jobs 2 --rolling-shutter " + mode +
                         " --out " + out.string(),
                     &log),
              0)
        << log;
    return ReadJson(out / "stability.json");
  }

  fs::path Plan() {
    std::string log;
    const fs::path plan = dir_ / "plan";
    EXPECT_EQ(RunCli("stability" + data_ + kExperiment + " --rolling-shutter off,rectify --plan " +
                         plan.string(),
                     &log),
              0)
        << log;
    EXPECT_EQ(Lines(plan / "jobs.txt").size(), 8u) << log;
    return plan;
  }

  // Line kKilledLine with the fault injected (the job kills itself after some frames); the
  // original lines, to restore.
  std::vector<std::string> InjectKill(const fs::path& plan) {
    const std::vector<std::string> lines = Lines(plan / "jobs.txt");
    std::vector<std::string> faulty = lines;
    faulty[kKilledLine - 1] = "RSSLAM_FAULT_KILL_AFTER_FRAMES=" + std::to_string(kKillAfterFrames) +
                              " " + faulty[kKilledLine - 1];
    WriteLines(plan / "jobs.txt", faulty);
    return lines;
  }

  // After the killed run: collect says which seed is missing and counts only the runs before it.
  void ExpectKilledRunMissing(const fs::path& plan) {
    const fs::path setup = plan / "seq-rs-rectify";
    EXPECT_FALSE(fs::exists(setup / "results" / "seed_0001.csv"));
    // It died midway: its trajectory (written as it goes) has some frames, not all.
    const size_t tracked = Lines(setup / "runs" / "seed_0001" / "trajectory.txt").size();
    EXPECT_GT(tracked, 0u);
    EXPECT_LT(tracked, static_cast<size_t>(kFrames));
    std::string log;
    EXPECT_EQ(RunCli("stability --collect " + plan.string(), &log), 4) << log;
    EXPECT_NE(log.find("missing: seed 1 (jobs.txt line " + std::to_string(kKilledLine) + ")"),
              std::string::npos)
        << log;
    const nlohmann::json j = ReadJson(setup / "stability.json");
    EXPECT_FALSE(j["complete"].get<bool>());
    EXPECT_EQ(j["plan"]["missing_seeds"], nlohmann::json::array({1}));
    EXPECT_EQ(j["plan"]["runs_used"], 1);  // seed 0 only: eq. 3.6 needs the runs in seed order
    EXPECT_TRUE(ReadJson(plan / "seq-rs-off" / "stability.json")["complete"].get<bool>());
  }

  // Collects (twice: the second must change nothing) and compares every setup with its local run.
  void ExpectCollectedEqualsLocal(const fs::path& plan) {
    std::string log;
    ASSERT_EQ(RunCli("stability --collect " + plan.string(), &log), 0) << log;
    const std::string first = ReadText(plan / "seq-rs-rectify" / "stability.json");
    ASSERT_EQ(RunCli("stability --collect " + plan.string(), &log), 0) << log;
    EXPECT_EQ(ReadText(plan / "seq-rs-rectify" / "stability.json"), first);
    for (const std::string mode : {"off", "rectify"}) {
      const nlohmann::json local = Local(mode);
      const nlohmann::json collected = ReadJson(plan / ("seq-rs-" + mode) / "stability.json");
      ExpectSameOutcome(local, collected, mode);
    }
    EXPECT_TRUE(fs::exists(plan / "seq-rs-rectify" / "report" / "index.html"));
    EXPECT_TRUE(fs::exists(plan / "report" / "index.html"));
  }

  static void ExpectSameOutcome(const nlohmann::json& local, const nlohmann::json& collected,
                                const std::string& what) {
    ASSERT_TRUE(local["complete"].get<bool>()) << what;
    for (const char* key : {"complete", "successes", "runs", "runs_after_last_success",
                            "runs_per_success", "mean_runs", "std_runs", "success_rate",
                            "ate_rmse_m", "hedborg_m2", "hedborg_per_m", "setup"}) {
      EXPECT_EQ(local[key], collected[key]) << what << ": " << key;
    }
    const auto& a = local["counted_runs"];
    const auto& b = collected["counted_runs"];
    ASSERT_EQ(a.size(), b.size()) << what;
    ASSERT_GE(a.size(), 3u) << what;
    for (size_t i = 0; i < a.size(); ++i) {
      // Everything but the wall-clock rate, bit for bit (the runs are synchronous and seeded).
      for (const char* key : {"seed", "success", "frames", "lost", "reinitialisations",
                              "ate_rmse_m", "hedborg_m2", "hedborg_per_m"}) {
        EXPECT_EQ(a[i][key], b[i][key]) << what << " run " << i << ": " << key;
      }
      EXPECT_FALSE(b[i]["ate_rmse_m"].is_null()) << what;
    }
  }

  fs::path dir_;
  std::string data_;
};

TEST_F(ScaleOutTest, GnuParallelWithAKilledTaskCollectsToTheLocalResult) {
  if (!Have("parallel")) GTEST_SKIP() << "GNU parallel not installed (scripts/install-deps.sh)";
  const fs::path plan = Plan();
  const std::vector<std::string> lines = InjectKill(plan);
  std::string log;
  // One job failed (killed): parallel says so in its exit code.
  EXPECT_EQ(Shell("bash " + (plan / "run-parallel.sh").string() + " --jobs 2", &log), 1) << log;
  WriteLines(plan / "jobs.txt", lines);
  ExpectKilledRunMissing(plan);
  // Rerunning just that line completes the experiment.
  ASSERT_EQ(Shell("sed -n " + std::to_string(kKilledLine) + "p " + (plan / "jobs.txt").string() +
                      " | bash",
                  &log),
            0)
      << log;
  ExpectCollectedEqualsLocal(plan);
}

// The one-node cluster of scripts/slurm-local.sh, stopped when the test ends.
class LocalSlurm {
 public:
  // Empty conf() and the reason in `why` when it cannot start here.
  LocalSlurm() {
    std::string out;
    const int code = Shell(
        "bash " + (testing::SourceDir() / "scripts" / "slurm-local.sh").string() + " start", &out);
    const size_t at = out.rfind("SLURM_CONF=");
    if (code == 0 && at != std::string::npos) {
      conf_ = out.substr(at + 11);
      conf_.erase(conf_.find_last_not_of("\n ") + 1);
    } else {
      why_ = out;
    }
  }
  ~LocalSlurm() {
    if (conf_.empty()) return;
    std::string out;
    Shell("bash " + (testing::SourceDir() / "scripts" / "slurm-local.sh").string() + " stop " +
              fs::path(conf_).parent_path().string(),
          &out);
  }
  const std::string& conf() const { return conf_; }
  const std::string& why() const { return why_; }
  std::string Env() const { return "SLURM_CONF=" + conf_ + " PATH=$PATH:/usr/sbin "; }

 private:
  std::string conf_, why_;
};

TEST_F(ScaleOutTest, SlurmJobArrayWithAKilledTaskCollectsToTheLocalResult) {
  LocalSlurm slurm;
  if (slurm.conf().empty()) {
    // CI has root and the packages: there the cluster must start.
    if (std::getenv("CI")) FAIL() << "Slurm did not start in CI: " << slurm.why();
    GTEST_SKIP() << "a one-node Slurm cannot start here: " << slurm.why();
  }
  const fs::path plan = Plan();
  const std::string sbatch = (plan / "run-slurm.sbatch").string();
  const std::vector<std::string> lines = InjectKill(plan);
  std::string log;
  // --wait: until every task of the array has ended; non-zero as one failed.
  EXPECT_NE(Shell(slurm.Env() + "sbatch --wait " + sbatch, &log), 0) << log;
  WriteLines(plan / "jobs.txt", lines);
  ExpectKilledRunMissing(plan);
  EXPECT_TRUE(Shell("ls " + (plan / "logs").string() + " | grep -q '^slurm-.*_3.out$'", &log) == 0)
      << "no log of the killed task";
  // Just that task again (array index = line - 1).
  ASSERT_EQ(
      Shell(slurm.Env() + "sbatch --wait --array=" + std::to_string(kKilledLine - 1) + " " + sbatch,
            &log),
      0)
      << log;
  ExpectCollectedEqualsLocal(plan);
}

TEST_F(ScaleOutTest, SweepPlansEveryCombinationAndCollectsOneRowEach) {
  std::string log;
  const fs::path plan = dir_ / "sweep";
  ASSERT_EQ(RunCli("stability" + data_ +
                       " --successes 1 --max-runs 2 --rolling-shutter off --rolling-shutter "
                       "rectify --readout 0.01,0.02 --plan " +
                       plan.string(),
                   &log),
            0)
      << log;
  const std::vector<std::string> jobs = Lines(plan / "jobs.txt");
  ASSERT_EQ(jobs.size(), 8u);  // 2 modes x 2 readouts x 2 seeds
  const nlohmann::json p = ReadJson(plan / "plan.json");
  ASSERT_EQ(p["setups"].size(), 4u);
  const std::string first = p["setups"][0]["slug"];
  EXPECT_EQ(first, "seq-rs-off-readout-0-01");
  EXPECT_DOUBLE_EQ(ReadJson(plan / first / "config.json")["input"]["readout_s"].get<double>(),
                   0.01);
  EXPECT_NE(jobs[0].find("--job 0"), std::string::npos) << jobs[0];
  EXPECT_NE(jobs[4].find("--job 1"), std::string::npos) << jobs[4];  // seed-major
  // The resources come from the measured run: one dataset, one measurement.
  ASSERT_EQ(p["resources"]["measured"].size(), 1u);
  EXPECT_GT(p["resources"]["measured"][0]["peak_rss_mb"].get<double>(), 10.0);
  const std::string sbatch = ReadText(plan / "run-slurm.sbatch");
  EXPECT_NE(sbatch.find("#SBATCH --array=0-7%"), std::string::npos) << sbatch;
  EXPECT_NE(
      sbatch.find("#SBATCH --mem=" + std::to_string(p["resources"]["mem_mb"].get<int>()) + "M"),
      std::string::npos)
      << sbatch;
  EXPECT_GE(p["resources"]["mem_mb"].get<double>(),
            p["resources"]["measured"][0]["peak_rss_mb"].get<double>());
  // Planning the same again keeps the plan; another experiment in the folder is refused.
  ASSERT_EQ(RunCli("stability" + data_ +
                       " --successes 1 --max-runs 2 --rolling-shutter off,rectify --readout "
                       "0.01,0.02 --plan " +
                       plan.string(),
                   &log),
            0)
      << log;
  EXPECT_EQ(
      RunCli("stability" + data_ + " --successes 1 --max-runs 3 --plan " + plan.string(), &log), 2);
  EXPECT_NE(log.find("another plan"), std::string::npos) << log;

  for (const std::string& line : jobs) ASSERT_EQ(Shell(line, &log), 0) << line << "\n" << log;
  ASSERT_EQ(RunCli("stability --collect " + plan.string(), &log), 0) << log;
  const nlohmann::json sweep = ReadJson(plan / "sweep.json");
  ASSERT_EQ(sweep["setups"].size(), 4u);
  const std::string md = ReadText(plan / "sweep.md");
  for (const auto& s : sweep["setups"]) {
    EXPECT_TRUE(s["stability"]["complete"].get<bool>()) << s["name"];
    EXPECT_NE(md.find("| " + s["name"].get<std::string>() + " |"), std::string::npos) << md;
  }
  // A sweep needs --plan.
  EXPECT_EQ(
      RunCli("stability" + data_ + " --rolling-shutter off,rectify --out " + (dir_ / "no").string(),
             &log),
      2);
  EXPECT_NE(log.find("--plan"), std::string::npos) << log;
}

TEST_F(ScaleOutTest, DemoPlanMakesTheDemosRuns) {
  std::string log;
  const std::string demo = "demo --preset slow --texture procedural --frames " +
                           std::to_string(kFrames) +
                           " --setups GS/off,RS/rectify --successes 1 --max-runs 2";
  ASSERT_EQ(RunCli(demo + " --jobs 2 --out " + (dir_ / "local").string(), &log), 0) << log;
  const fs::path plan = dir_ / "plan";
  ASSERT_EQ(RunCli(demo + " --plan " + plan.string(), &log), 0) << log;
  for (const std::string& line : Lines(plan / "jobs.txt"))
    ASSERT_EQ(Shell(line, &log), 0) << line << "\n" << log;
  ASSERT_EQ(RunCli("stability --collect " + plan.string(), &log), 0) << log;
  const nlohmann::json table = ReadJson(dir_ / "local" / "report" / "table.json");
  const nlohmann::json sweep = ReadJson(plan / "sweep.json");
  ASSERT_EQ(sweep["setups"].size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const auto& row = table["setups"][i];
    const auto& s = sweep["setups"][i];
    ASSERT_EQ(row["setup"], s["name"]);
    // The demo's row is its first run: the same run, the same error.
    EXPECT_EQ(row["ate_rmse_m"], s["stability"]["counted_runs"][0]["ate_rmse_m"]) << s["name"];
    EXPECT_EQ(row["stability"]["runs_per_success"], s["stability"]["runs_per_success"]);
  }
}

}  // namespace
}  // namespace rsslam
