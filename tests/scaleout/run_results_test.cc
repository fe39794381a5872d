// The result files of a plan's runs (apps/rsslam/stability_plan.h): written whole, read back by
// seed, a temporary of a killed task ignored, a file that is not its seed's row refused.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "rsslam/util/error.h"
#include "stability_plan.h"
#include "support/test_paths.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

StabilityRun Finished(uint64_t seed, bool ok) {
  StabilityRun r;
  r.seed = seed;
  r.success = ok;
  r.frames = 30;
  r.lost = ok ? 0 : 4;
  r.tracked = r.frames - r.lost;
  r.ate_rmse_m = 0.001 * (seed + 1) / 3.0;
  return r;
}

TEST(RunResults, WrittenWholeAndReadBackBySeed) {
  const fs::path dir = testing::ScratchDir("run_results");
  fs::create_directories(dir / "results");
  WriteRunResult(RunResultPath(dir.string(), 2), Finished(2, true));
  WriteRunResult(RunResultPath(dir.string(), 0), Finished(0, false));
  // What a task killed while writing leaves: its temporary, never a result.
  std::ofstream(RunResultPath(dir.string(), 1) + ".tmp4242") << StabilityCsvHeader() << "\n1,";
  EXPECT_EQ(fs::path(RunResultPath(dir.string(), 2)).filename(), "seed_0002.csv");
  const std::map<uint64_t, StabilityRun> runs = ReadRunResults(dir.string());
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_FALSE(runs.at(0).success);
  EXPECT_TRUE(runs.at(2).success);
  EXPECT_EQ(*runs.at(2).ate_rmse_m, *Finished(2, true).ate_rmse_m);  // the same double
  // Writing left no temporary of its own.
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(dir / "results")) files.insert(e.path().filename());
  EXPECT_EQ(files,
            (std::set<std::string>{"seed_0000.csv", "seed_0001.csv.tmp4242", "seed_0002.csv"}));
}

TEST(RunResults, AFileThatIsNotItsSeedsRowIsRefusedNamingIt) {
  const fs::path dir = testing::ScratchDir("run_results_bad");
  fs::create_directories(dir / "results");
  // seed_0003.csv holding seed 4's row (a copied file).
  WriteRunResult(RunResultPath(dir.string(), 3), Finished(4, true));
  try {
    ReadRunResults(dir.string());
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("seed_0003.csv"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(ReadRunResults((dir / "none").string()).empty());  // no results yet
}

}  // namespace
}  // namespace rsslam::app
