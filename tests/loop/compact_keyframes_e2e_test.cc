// Compact keyframes (map.full_keyframes) end to end: keyframes outside the active map are kept
// compact and restored for loop constraints and relocalisations, so a run that compacts all but
// the two newest gives the same trajectory and keyframes, byte for byte, as one that keeps every
// keyframe whole, in less memory.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "support/cli.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;

using testing::CliResult;
using testing::ReadJson;
using testing::RunCli;

struct Outputs {
  std::string trajectory, keyframes;
  nlohmann::json summary;
};

Outputs RunWith(const fs::path& seq, const fs::path& out, int full_keyframes,
                const std::string& extra) {
  const fs::path config = out.string() + ".yaml";
  std::ofstream(config) << "map:\n  full_keyframes: " << full_keyframes << "\n";
  const CliResult r = RunCli("run --dataset " + seq.string() + " --out " + out.string() +
                             " --quiet --config " + config.string() + " " + extra);
  EXPECT_EQ(r.exit_code, 0) << r.all();
  return {testing::ReadText(out / "trajectory.txt"), testing::ReadText(out / "keyframes.txt"),
          ReadJson(out / "summary.json")};
}

void ExpectSameRun(const Outputs& compact, const Outputs& whole) {
  ASSERT_GT(whole.trajectory.size(), 1000u);
  EXPECT_EQ(compact.trajectory, whole.trajectory);
  EXPECT_EQ(compact.keyframes, whole.keyframes);
  EXPECT_EQ(compact.summary["keyframes"], whole.summary["keyframes"]);
  // Compaction did happen.
  EXPECT_LT(compact.summary["keyframe_memory_mb"].get<double>(),
            whole.summary["keyframe_memory_mb"].get<double>());
}

TEST(CompactKeyframesE2E, LoopClosedOnCompactKeyframesGivesTheSameRun) {
  const fs::path dir = testing::ScratchDir("compact_keyframes_loop");
  const CliResult sim = RunCli(
      "simulate --texture procedural --preset loop --duration 10 --speed-scale 2 --width 320 "
      "--height 240 --fx 250 --seed 3 --quiet --out " +
      (dir / "loop").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.all();
  const Outputs compact = RunWith(dir / "loop" / "gs", dir / "compact", 2, "--seed 1");
  const Outputs whole = RunWith(dir / "loop" / "gs", dir / "whole", -1, "--seed 1");
  EXPECT_GE(whole.summary["loop_constraints"].get<int>(), 1);
  ExpectSameRun(compact, whole);
  // Every keyframe but the two newest is compact at the end: well under the whole ones' memory
  // (a relocalisation restores its keyframe whole, hence not in the other test).
  EXPECT_LT(compact.summary["keyframe_memory_mb"].get<double>(),
            0.6 * whole.summary["keyframe_memory_mb"].get<double>());
}

TEST(CompactKeyframesE2E, RelocalisationsOntoCompactKeyframesGiveTheSameRun) {
  // The golden test's rolling-shutter sequence tracked as global shutter: it loses track and
  // relocalises many times.
  const fs::path dir = testing::ScratchDir("compact_keyframes_reloc");
  const CliResult sim = RunCli(
      "simulate --texture procedural --preset fast --frames 80 --seed 5 --width 320 --height 240 "
      "--fx 250 --quiet --out " +
      (dir / "seq").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.all();
  const std::string off = "--seed 0 --rolling-shutter off";
  const Outputs compact = RunWith(dir / "seq" / "rs", dir / "compact", 2, off);
  const Outputs whole = RunWith(dir / "seq" / "rs", dir / "whole", -1, off);
  EXPECT_GE(whole.summary["relocalised"].get<int>(), 3);
  ExpectSameRun(compact, whole);
}

}  // namespace
}  // namespace rsslam
