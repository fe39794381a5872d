// Compact keyframes (map.full_keyframes) and keyframes spilled to disk (map.compact_in_memory)
// end to end: keyframes outside the active map are kept compact, the older ones in a file, and
// restored for loop constraints and relocalisations, so a run that compacts all but the two newest
// and spills every compact one gives the same trajectory and keyframes, byte for byte, as one
// that keeps every keyframe whole, in less memory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "rsslam/image/image_io.h"
#include "rsslam/io/trajectory_io.h"
#include "support/cli.h"
#include "support/test_paths.h"
#include "support/trajectory_eval.h"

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

struct MapConfig {
  int full_keyframes = -1, compact_in_memory = -1;
};
constexpr MapConfig kWhole{-1, -1}, kCompact{2, -1}, kSpilled{2, 0};

Outputs RunWith(const fs::path& seq, const fs::path& out, MapConfig map,
                const std::string& extra) {
  const fs::path config = out.string() + ".yaml";
  std::ofstream(config) << "map:\n  full_keyframes: " << map.full_keyframes
                        << "\n  compact_in_memory: " << map.compact_in_memory << "\n";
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

// The spilled run holds less in memory than the compact one, the rest on disk, and no error.
void ExpectSpilled(const Outputs& spilled, const Outputs& compact) {
  EXPECT_EQ(compact.summary["keyframes_on_disk"].get<int>(), 0);
  EXPECT_GE(spilled.summary["keyframes_on_disk"].get<int>(),
            spilled.summary["keyframes"].get<int>() - 4);
  EXPECT_GT(spilled.summary["keyframe_cache_mb"].get<double>(), 0.0);
  EXPECT_EQ(spilled.summary["keyframe_cache_error"].get<std::string>(), "");
  EXPECT_LT(spilled.summary["keyframe_memory_mb"].get<double>(),
            0.5 * compact.summary["keyframe_memory_mb"].get<double>());
}

struct Relocalised {
  int64_t index = 0;
  double t_s = 0;
  int keyframe_id = -1, newest_before = -1;  // the keyframe, and the newest keyframe made then
};

std::vector<Relocalised> RelocalisedFrames(const fs::path& frames_csv) {
  std::istringstream in(testing::ReadText(frames_csv));
  std::string line;
  std::getline(in, line);  // header: index,t_s,state,keyframe_id,new_keyframe,...
  std::vector<Relocalised> out;
  int newest = -1;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string index, t, state, keyframe;
    std::getline(row, index, ',');
    std::getline(row, t, ',');
    std::getline(row, state, ',');
    std::getline(row, keyframe, ',');
    const int id = keyframe.empty() ? -1 : std::stoi(keyframe);
    if (state == "relocalised") out.push_back({std::stoll(index), std::stod(t), id, newest});
    newest = std::max(newest, id);
  }
  return out;
}

// Frames relocalised onto a keyframe at least `age` ids older than the newest then.
int RelocalisedOntoOld(const fs::path& frames_csv, int age) {
  int count = 0;
  for (const Relocalised& r : RelocalisedFrames(frames_csv)) {
    count += r.keyframe_id + age <= r.newest_before;
  }
  return count;
}

TEST(CompactKeyframesE2E, LoopClosedOnCompactKeyframesGivesTheSameRun) {
  const fs::path dir = testing::ScratchDir("compact_keyframes_loop");
  const CliResult sim = RunCli(
      "simulate --texture procedural --preset loop --duration 10 --speed-scale 2 --width 320 "
      "--height 240 --fx 250 --seed 3 --quiet --out " +
      (dir / "loop").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.all();
  const Outputs compact = RunWith(dir / "loop" / "gs", dir / "compact", kCompact, "--seed 1");
  const Outputs spilled = RunWith(dir / "loop" / "gs", dir / "spilled", kSpilled, "--seed 1");
  const Outputs whole = RunWith(dir / "loop" / "gs", dir / "whole", kWhole, "--seed 1");
  EXPECT_GE(whole.summary["loop_constraints"].get<int>(), 1);
  ExpectSameRun(compact, whole);
  ExpectSameRun(spilled, whole);
  ExpectSpilled(spilled, compact);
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
  const Outputs compact = RunWith(dir / "seq" / "rs", dir / "compact", kCompact, off);
  const Outputs spilled = RunWith(dir / "seq" / "rs", dir / "spilled", kSpilled, off);
  const Outputs whole = RunWith(dir / "seq" / "rs", dir / "whole", kWhole, off);
  EXPECT_GE(whole.summary["relocalised"].get<int>(), 3);
  ExpectSameRun(compact, whole);
  ExpectSameRun(spilled, whole);
  // Relocalised onto a keyframe that was on disk then (more than two ids older than the newest).
  EXPECT_GE(RelocalisedOntoOld(dir / "spilled" / "frames.csv", 3), 1);
}

TEST(CompactKeyframesE2E, BackAtItsStartAfterALossItRelocalisesOntoTheFirstKeyframesFromDisk) {
  // A lap and a bit; the camera is covered for half a second as it comes back to where it
  // started, and moves on meanwhile (about 0.7 m), so that it must be found again in the map's
  // first keyframes, which are on disk by then.
  const fs::path dir = testing::ScratchDir("compact_keyframes_return");
  const CliResult sim = RunCli(
      "simulate --texture procedural --preset loop --duration 12 --speed-scale 2 --width 320 "
      "--height 240 --fx 250 --seed 3 --quiet --out " +
      (dir / "loop").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.all();
  const fs::path seq = dir / "loop" / "gs";
  for (int i = 290; i <= 305; ++i) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    SaveImagePng8(ImageF(320, 240, 0.0f), (seq / "images" / name).string());
  }
  const Outputs spilled = RunWith(seq, dir / "spilled", kSpilled, "--seed 1");
  const Outputs whole = RunWith(seq, dir / "whole", kWhole, "--seed 1");
  ExpectSameRun(spilled, whole);

  const std::vector<Relocalised> relocalised = RelocalisedFrames(dir / "spilled" / "frames.csv");
  const auto early = std::find_if(relocalised.begin(), relocalised.end(), [](const auto& r) {
    return r.index > 305 && r.keyframe_id <= 2 && r.keyframe_id + 3 <= r.newest_before;
  });
  ASSERT_NE(early, relocalised.end()) << "no relocalisation onto one of the first keyframes";
  // Found at the right place: after a Sim(3) alignment of the whole run, the frames from there
  // on are within 5 cm of the truth (a 6 m lap).
  const auto gt = ReadTumTrajectory((seq / "groundtruth.txt").string());
  const auto est = ReadTumTrajectory((dir / "spilled" / "trajectory.txt").string());
  const eval::EvalResult e = testing::AteByTime(gt.poses, est.poses);
  int after = 0;
  for (size_t k = 0; k < e.key.size(); ++k) {
    if (e.key[k] < early->t_s - 1e-6) continue;
    ++after;
    EXPECT_LT(e.error_m[k], 0.05) << "at " << e.key[k] << " s";
  }
  EXPECT_GE(after, 10);
}

}  // namespace
}  // namespace rsslam
