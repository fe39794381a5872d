// The README's library example: the README shows the file as it is compiled here, and run on a
// simulated rolling-shutter sequence it prints a trajectory close to the ground truth.
#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <string>

#include "rsslam/io/trajectory_io.h"
#include "support/cli.h"
#include "support/test_paths.h"
#include "support/trajectory_eval.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;

TEST(LibraryExample, TheReadmeShowsTheCompiledExample) {
  const std::string readme = testing::ReadText(testing::SourceDir() / "README.md");
  std::string example = testing::ReadText(testing::SourceDir() / "examples" / "library_example.cc");
  ASSERT_FALSE(example.empty());
  EXPECT_NE(readme.find("```cpp\n" + example + "```"), std::string::npos)
      << "README.md must show examples/library_example.cc verbatim in a ```cpp block";
}

TEST(LibraryExample, TracksASimulatedSequence) {
  const fs::path dir = testing::ScratchDir("library_example");
  const testing::CliResult sim = testing::RunCli(
      "simulate --preset slow --frames 60 --seed 1 --width 320 --height 240 --fx 250 --quiet "
      "--out " +
      (dir / "seq").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.all();
  const fs::path out = dir / "trajectory.txt";
  const std::string cmd = std::string("'") + RSSLAM_LIBRARY_EXAMPLE + "' '" +
                          (dir / "seq" / "rs").string() + "' > '" + out.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const TrajectoryFile est = ReadTumTrajectory(out.string());
  const TrajectoryFile gt = ReadTumTrajectory((dir / "seq" / "rs" / "groundtruth.txt").string());
  EXPECT_GE(est.poses.size(), 58u);
  const double ate = testing::AteByTime(gt.poses, est.poses).ate_m.rmse;
  const double path = testing::PathLengthM(gt.poses);
  std::printf("library example: %zu poses, ATE %.4f m over a %.3f m path\n", est.poses.size(), ate,
              path);
  EXPECT_LT(ate, 0.05 * path);
}

}  // namespace
}  // namespace rsslam
