// Bad `rsslam simulate` options give one clear error line and a non-zero exit, before any
// rendering.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "support/cli.h"

namespace rsslam::testing {
namespace {

struct BadCase {
  std::string args;
  std::string must_mention;
};

TEST(SimulateCli, BadOptionsAreClearErrors) {
  const auto dir = ScratchDir("simulate_bad");
  const std::string out = "--out '" + (dir / "out").string() + "' --quiet ";
  {
    std::ofstream f(dir / "a_file");
    f << "x";
  }
  const std::string under_file =
      "--quiet --frames 2 --out '" + (dir / "a_file" / "sub").string() + "'";
  // A 3 s recording (TUM) and the same poses as KITTI (no times).
  const std::string tum = (dir / "rec.txt").string(), kitti = (dir / "rec_kitti.txt").string();
  {
    std::ofstream t(tum), k(kitti);
    for (int i = 0; i <= 300; ++i) {
      t << 10 + i / 100.0 << " " << 0.001 * i << " 0 0 0 0 0 1\n";
      k << "1 0 0 " << 0.001 * i << " 0 1 0 0 0 0 1 0\n";
    }
  }
  const BadCase cases[] = {
      {"--readout -0.01", "--readout"},
      {"--readout 0.05 --fps 30", "frame interval"},
      {"--preset bumpy", "--preset"},
      {"--scene forest", "--scene"},
      {"--frames 0", "--frames"},
      {"--duration 0", "--duration"},
      {"--speed-scale -2", "--speed-scale"},
      {"--noise -1", "--noise"},
      {"--fx 0", "focal"},
      {"--width 0", "size"},
      {"--texture does_not_exist.png --frames 1", "does_not_exist.png"},
      {"--trajectory does_not_exist.txt --frames 2", "does_not_exist.txt"},
      {"--trajectory '" + kitti + "' --frames 2", "times"},
      {"--trajectory '" + tum + "' --frames 2 --speed-scale 2", "--speed-scale"},
      {"--trajectory '" + tum + "' --frames 2 --body-to-cam 0,0,0,0,0,0,1", "--body-to-cam"},
      {"--trajectory '" + tum + "' --start 2.5 --frames 30", "recording ends at 3.000 s"},
      {"--trajectory '" + tum + "' --start 0.01 --frames 2", "earliest start is 0.050 s"},
      {"--start 1 --frames 2", "--trajectory"},
  };
  for (const BadCase& c : cases) {
    const CliResult r = RunCli("simulate " + out + c.args);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_NE(r.err.find(c.must_mention), std::string::npos) << c.args << " -> " << r.err;
    EXPECT_NE(r.err.find("error"), std::string::npos) << c.args << " -> " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << " -> " << r.err;
  }
  const CliResult r = RunCli("simulate " + under_file);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("cannot create output folder"), std::string::npos) << r.err;
  // Nothing was written for the rejected runs.
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "gs" / "times.txt"));
}

TEST(SimulateCli, MissingOutIsAnError) {
  const auto dir = ScratchDir("simulate_noout");
  const CliResult r = RunCli("simulate --frames 1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace rsslam::testing
