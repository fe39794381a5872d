// The default run of a fixed simulated sequence (synchronous, run seed 0) gives the same
// trajectory.txt and keyframes.txt, byte for byte, as recorded at the commit before the
// product-surface refactor (one case per rolling-shutter mode). A change that means to move
// default results must say so and record the new hashes here with its measurements.
#include <gtest/gtest.h>

#include <cstdint>
#include <ostream>
#include <string>

#include "support/cli.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::RunCli;

// FNV-1a, 64 bit: a stable hash of the file's bytes.
uint64_t Fnv1a(const std::string& bytes) {
  uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string Hex(uint64_t v) {
  char s[17];
  std::snprintf(s, sizeof(s), "%016llx", static_cast<unsigned long long>(v));
  return s;
}

// The fast preset's rotation bursts make the rolling-shutter modes differ, at a size that keeps
// a run to seconds. ctest runs each case in a process of its own, possibly at once: each
// simulates into its own folder (the simulator is deterministic).
fs::path Simulate(const fs::path& dir) {
  const CliResult r = RunCli(
      "simulate --texture procedural --preset fast --frames 80 --seed 5 --width 320 --height 240 "
      "--fx 250 --quiet "
      "--out " +
      (dir / "seq").string());
  EXPECT_EQ(r.exit_code, 0) << r.all();
  return dir / "seq";
}

struct Golden {
  const char* name;
  const char* shutter;  // gs | rs
  const char* mode;
  const char* trajectory_hash;
  const char* keyframes_hash;
};

void PrintTo(const Golden& g, std::ostream* os) { *os << g.name; }

class GoldenTrajectory : public ::testing::TestWithParam<Golden> {};

TEST_P(GoldenTrajectory, DefaultRunIsBitIdentical) {
  const Golden& g = GetParam();
  const fs::path dir = testing::ScratchDir(std::string("golden_") + g.name);
  const fs::path out = dir / "out";
  const CliResult r = RunCli("run --dataset " + (Simulate(dir) / g.shutter).string() + " --out " +
                             out.string() + " --seed 0 --quiet --rolling-shutter " + g.mode);
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const std::string trajectory = testing::ReadText(out / "trajectory.txt");
  const std::string keyframes = testing::ReadText(out / "keyframes.txt");
  ASSERT_GT(trajectory.size(), 1000u);
  EXPECT_EQ(Hex(Fnv1a(trajectory)), g.trajectory_hash) << g.name;
  EXPECT_EQ(Hex(Fnv1a(keyframes)), g.keyframes_hash) << g.name;
}

INSTANTIATE_TEST_SUITE_P(
    Modes, GoldenTrajectory,
    ::testing::Values(Golden{"gs_off", "gs", "off", "9f8ab15cf4d8c151", "c37e5fb4bc28d32d"},
                      Golden{"rs_off", "rs", "off", "2b83ba8ac33ddb8e", "5755f309093a2ea7"},
                      Golden{"rs_rectify", "rs", "rectify", "f9dffa2ce9e78249", "65c5eb30688c30e0"},
                      Golden{"rs_aware", "rs", "aware", "9e080765c03cca9c", "ed7c5e140583d60d"}),
    [](const ::testing::TestParamInfo<Golden>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace rsslam
