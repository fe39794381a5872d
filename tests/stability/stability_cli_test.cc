// `rsslam stability` end to end on a short simulated sequence: CSV and JSON, per-run ATE against
// the ground truth, resuming, and refusing to mix settings.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/cli.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;

int CountRows(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  int n = -1;  // header
  while (std::getline(in, line)) ++n;
  return n;
}

TEST(StabilityCli, RunsUntilNSuccessesWritesCsvJsonAndResumes) {
  const fs::path dir = testing::ScratchDir("stability_cli");
  std::string log;
  ASSERT_EQ(
      RunCli("simulate --texture procedural --preset slow --frames 30 --seed 2 --quiet --out " + (dir / "seq").string(),
             &log),
      0)
      << log;
  const std::string common = "stability --dataset " + (dir / "seq" / "gs").string() + " --gt " +
                             (dir / "seq" / "gs" / "groundtruth.txt").string() + " --out " +
                             (dir / "out").string() + " --max-runs 3 --jobs 2";
  ASSERT_EQ(RunCli(common + " --successes 2", &log), 0) << log;
  EXPECT_NE(log.find("mu_runs"), std::string::npos) << log;

  std::ifstream in(dir / "out" / "stability.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const int successes = j["successes"], runs = j["runs"];
  EXPECT_TRUE(j["complete"].get<bool>());
  EXPECT_LE(successes, 2);
  EXPECT_LE(runs, 3);
  EXPECT_GE(runs, successes);
  // The counted runs are seeds 0, 1, … with every run's ATE against the ground truth, and the
  // runs made for each success add up to all counted runs.
  int sum = j["runs_after_last_success"];
  for (int r : j["runs_per_success"]) sum += r;
  EXPECT_EQ(sum, runs);
  ASSERT_EQ(j["counted_runs"].size(), static_cast<size_t>(runs));
  for (int i = 0; i < runs; ++i) {
    const auto& run = j["counted_runs"][i];
    EXPECT_EQ(run["seed"], i);
    EXPECT_EQ(run["success"].get<bool>(), run["lost"].get<int>() == 0);
    ASSERT_FALSE(run["ate_rmse_m"].is_null());
    // 30 frames of slow motion on global shutter: centimetres at most, if the run is right.
    EXPECT_LT(run["ate_rmse_m"].get<double>(), 0.05);
    EXPECT_TRUE(
        fs::exists(dir / "out" / "runs" / ("seed_000" + std::to_string(i)) / "trajectory.txt"));
  }
  const int rows = CountRows(dir / "out" / "stability.csv");
  EXPECT_GE(rows, runs);

  // Resuming the finished experiment makes no new run; asking for more successes continues it.
  ASSERT_EQ(RunCli(common + " --successes 2", &log), 0) << log;
  EXPECT_NE(log.find("resuming"), std::string::npos) << log;
  EXPECT_EQ(CountRows(dir / "out" / "stability.csv"), rows);

  // Other settings in the same folder are refused, naming what differs.
  EXPECT_EQ(RunCli(common + " --successes 2 --rolling-shutter rectify", &log), 2);
  EXPECT_NE(log.find("rolling_shutter"), std::string::npos) << log;
}

TEST(StabilityCli, BadFlagsGiveOneLineAndNonZeroExit) {
  const fs::path dir = testing::ScratchDir("stability_cli_bad");
  std::string log;
  EXPECT_EQ(RunCli("stability --dataset " + (dir / "nope").string() + " --out " +
                       (dir / "out").string() + " --successes 5 --max-runs 2",
                   &log),
            2);
  EXPECT_NE(log.find("max-runs"), std::string::npos) << log;
  EXPECT_EQ(
      RunCli("stability --dataset " + (dir / "nope").string() + " --out " + (dir / "out2").string(),
             &log),
      2);
  EXPECT_NE(log.find("nope"), std::string::npos) << log;
}

}  // namespace
}  // namespace rsslam
