#include "rsslam/io/trajectory_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "rsslam/util/error.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

using testing::ScratchDir;

std::string WriteFile(const std::string& dir_name, const std::string& name,
                      const std::string& text) {
  const auto path = (ScratchDir(dir_name) / name).string();
  std::ofstream(path) << text;
  return path;
}

// Expects an InputError that names `path` and `line` and mentions `needle`.
template <typename F>
void ExpectInputError(F&& f, const std::string& path, int line, const std::string& needle) {
  try {
    f();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(TumTrajectory, AcceptsCommentsBlankLinesTabsAndNormalisesQuaternion) {
  const std::string path = WriteFile("tum_ok", "t.txt",
                                     "# timestamp tx ty tz qx qy qz qw\n"
                                     "\n"
                                     "1.0 1 2 3   0 0 0 2\n"
                                     "  2.5\t4\t5\t6\t0 0 1 1  \n"
                                     "# trailing comment\n");
  const TrajectoryFile f = ReadTumTrajectory(path);
  ASSERT_EQ(f.poses.size(), 2u);
  EXPECT_TRUE(f.has_times);
  EXPECT_EQ(f.frame_index, (std::vector<long long>{0, 1}));
  EXPECT_DOUBLE_EQ(f.poses[1].t, 2.5);
  EXPECT_EQ(f.poses[0].T_w_c.translation(), Vec3(1, 2, 3));
  EXPECT_NEAR(f.poses[0].T_w_c.so3().quaternion().norm(), 1.0, 1e-15);
  // (0, 0, 1, 1)/√2 = 90° about z: maps x to y.
  EXPECT_NEAR((f.poses[1].T_w_c.so3() * Vec3(1, 0, 0) - Vec3(0, 1, 0)).norm(), 0.0, 1e-15);
}

TEST(TumTrajectory, WriteThenReadGivesTheSameDoubles) {
  Trajectory poses;
  for (int i = 0; i < 5; ++i) {
    StampedPose p;
    p.t = 1305031102.160407 + 0.0333 * i;
    p.T_w_c = SE3::Exp((Vec6() << 0.1 * i, -0.3, 1.0 / 3.0, 0.2, -0.1 * i, 0.7).finished());
    poses.push_back(p);
  }
  const auto path = (ScratchDir("tum_rw") / "t.txt").string();
  WriteTumTrajectory(path, poses);
  const TrajectoryFile f = ReadTumTrajectory(path);
  ASSERT_EQ(f.poses.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(f.poses[i].t, poses[i].t);
    EXPECT_EQ(f.poses[i].T_w_c.translation(), poses[i].T_w_c.translation());
    EXPECT_LT((f.poses[i].T_w_c.rotationMatrix() - poses[i].T_w_c.rotationMatrix()).norm(), 1e-15);
  }
}

TEST(TumTrajectory, RejectsBadLinesNamingFileAndLine) {
  struct Case {
    std::string text;
    int line;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {"1 0 0 nan 0 0 0 1\n", 1, "tz"},
      {"1 0 0 0 0 0 0 inf\n", 1, "qw"},
      {"1 0 0 0 0 0 0\n", 1, "expected 8 fields"},
      {"1 0 0 0 0 0 0 1 9\n", 1, "expected 8 fields"},
      {"1 0 0 0 0 0 0 0\n", 1, "zero quaternion"},
      {"1 0 0 0 0 0 0 1\n2 a 0 0 0 0 0 1\n", 2, "tx"},
  };
  for (const Case& c : cases) {
    const std::string path = WriteFile("tum_bad", "bad.txt", c.text);
    SCOPED_TRACE(c.text);
    ExpectInputError([&] { ReadTumTrajectory(path); }, path, c.line, c.needle);
  }
  const std::string empty = WriteFile("tum_empty", "e.txt", "# nothing\n\n");
  ExpectInputError([&] { ReadTumTrajectory(empty); }, empty, 0, "at least one pose");
}

// As evo pairs them: a repeated stamp keeps its first line, out-of-order lines are sorted, and
// each such line is a warning naming the file and line.
TEST(TumTrajectory, RepeatedStampKeepsFirstLineAndWarns) {
  const std::string path = WriteFile("tum_dup", "d.txt",
                                     "# c\n"
                                     "1 0 0 0 0 0 0 1\n"
                                     "2 5 0 0 0 0 0 1\n"
                                     "2 7 0 0 0 0 0 1\n"
                                     "3 0 0 0 0 0 0 1\n");
  const TrajectoryFile f = ReadTumTrajectory(path);
  ASSERT_EQ(f.poses.size(), 3u);
  EXPECT_EQ(f.poses[1].T_w_c.translation().x(), 5.0);
  EXPECT_EQ(f.frame_index, (std::vector<long long>{0, 1, 2}));
  ASSERT_EQ(f.warnings.size(), 1u);
  EXPECT_EQ(f.warnings[0].rfind(path + ":4: timestamp 2 repeats line 3", 0), 0u) << f.warnings[0];
}

TEST(TumTrajectory, OutOfOrderLinesAreSortedAndWarned) {
  const std::string path = WriteFile("tum_unsorted", "u.txt",
                                     "3 3 0 0 0 0 0 1\n"
                                     "1 1 0 0 0 0 0 1\n"
                                     "# c\n"
                                     "2 2 0 0 0 0 0 1\n"
                                     "2 9 0 0 0 0 0 1\n");
  const TrajectoryFile f = ReadTumTrajectory(path);
  ASSERT_EQ(f.poses.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(f.poses[i].t, i + 1.0);
    EXPECT_EQ(f.poses[i].T_w_c.translation().x(), i + 1.0);
  }
  // Line 2 steps back; line 5 repeats line 4 (the first of the two in the file).
  ASSERT_EQ(f.warnings.size(), 2u);
  EXPECT_EQ(f.warnings[0].rfind(path + ":2: timestamp 1 comes before 3 (line 1)", 0), 0u)
      << f.warnings[0];
  EXPECT_EQ(f.warnings[1].rfind(path + ":5: timestamp 2 repeats line 4", 0), 0u) << f.warnings[1];
}

TEST(TumTrajectory, ManyRepeatedStampsAreSummedUp) {
  std::string text;
  for (int i = 0; i < 20; ++i) text += std::to_string(i / 2) + " 0 0 0 0 0 0 1\n";
  const std::string path = WriteFile("tum_many_dup", "m.txt", text);
  const TrajectoryFile f = ReadTumTrajectory(path);
  EXPECT_EQ(f.poses.size(), 10u);
  ASSERT_EQ(f.warnings.size(), 6u);  // five lines, then the count
  EXPECT_EQ(f.warnings[0].rfind(path + ":2:", 0), 0u) << f.warnings[0];
  EXPECT_EQ(f.warnings[5], path + ": 10 repeated timestamps, the first line of each kept");
}

TEST(KittiPoses, ReadsPlainAndIndexedLinesWithTimes) {
  const std::string dir = "kitti_ok";
  const auto root = ScratchDir(dir);
  const std::string plain = (root / "p.txt").string();
  const std::string indexed = (root / "i.txt").string();
  const std::string times = (root / "times.txt").string();
  std::ofstream(plain) << "1 0 0 1 0 1 0 2 0 0 1 3\n0 -1 0 4 1 0 0 5 0 0 1 6\n";
  std::ofstream(indexed) << "2 1 0 0 1 0 1 0 2 0 0 1 3\n5.0 1 0 0 7 0 1 0 8 0 0 1 9\n";
  std::ofstream(times) << "0.0\n0.1\n0.2\n0.3\n0.4\n0.5\n";

  const TrajectoryFile a = ReadKittiPoses(plain);
  ASSERT_EQ(a.poses.size(), 2u);
  EXPECT_FALSE(a.has_times);
  EXPECT_EQ(a.frame_index, (std::vector<long long>{0, 1}));
  EXPECT_EQ(a.poses[1].T_w_c.translation(), Vec3(4, 5, 6));
  EXPECT_NEAR((a.poses[1].T_w_c.so3() * Vec3(1, 0, 0) - Vec3(0, 1, 0)).norm(), 0, 1e-15);

  const TrajectoryFile b = ReadKittiPoses(indexed, times);
  EXPECT_TRUE(b.has_times);
  EXPECT_EQ(b.frame_index, (std::vector<long long>{2, 5}));
  EXPECT_DOUBLE_EQ(b.poses[0].t, 0.2);
  EXPECT_DOUBLE_EQ(b.poses[1].t, 0.5);

  // A plain file needs exactly one time per pose.
  ExpectInputError([&] { ReadKittiPoses(plain, times); }, times, 0, "one time per pose");
}

TEST(KittiPoses, RejectsBadLines) {
  struct Case {
    std::string text;
    int line;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {"1 0 0 1 0 1 0 2 0 0 1\n", 1, "expected 12 numbers"},
      {"1 0 0 1 0 1 0 2 0 0 1 3\n1 0 0 1 0 1 0 2 0 0 1 nan\n", 2, "pose entry (2,3)"},
      {"2 0 0 0 0 1 0 0 0 0 1 0\n", 1, "rotation matrix"},
      {"-1 0 0 0 0 1 0 0 0 0 1 0\n", 1, "rotation matrix"},
      {"3 1 0 0 0 0 1 0 0 0 0 1 0\n3 1 0 0 0 0 1 0 0 0 0 1 0\n", 2, "frame indices"},
      {"1.5 1 0 0 0 0 1 0 0 0 0 1 0\n", 1, "frame index"},
      // Found by fuzzing: an index beyond long long made the cast undefined.
      {"1e300 1 0 0 0 0 1 0 0 0 0 1 0\n", 1, "frame index"},
      {"9.3e18 1 0 0 0 0 1 0 0 0 0 1 0\n", 1, "frame index"},
  };
  for (const Case& c : cases) {
    const std::string path = WriteFile("kitti_bad", "bad.txt", c.text);
    SCOPED_TRACE(c.text);
    ExpectInputError([&] { ReadKittiPoses(path); }, path, c.line, c.needle);
  }
}

TEST(EurocGroundTruth, ReadsNanosecondsAndAppliesBodyToCamera) {
  const std::string path =
      WriteFile("euroc_ok", "data.csv",
                "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
                "q_RS_y [], q_RS_z [], v_x\n"
                "1403715524907143168,1,2,3,1,0,0,0,0.5\n"
                "1403715524912143104,1,2,3,0.70710678118654752,0,0,0.70710678118654752,0.5\n");
  const SE3 T_b_c(SO3(), Vec3(0.1, 0, 0));
  const TrajectoryFile f = ReadEurocGroundTruth(path, T_b_c);
  ASSERT_EQ(f.poses.size(), 2u);
  EXPECT_NEAR(f.poses[0].t, 1403715524.907143168, 1e-6);
  // Seconds as double near 1.4e9 resolve 2.4e-7 s; that is the precision the API offers.
  EXPECT_NEAR(f.poses[1].t - f.poses[0].t, 0.004999936, 2.5e-7);
  EXPECT_LT((f.poses[0].T_w_c.translation() - Vec3(1.1, 2, 3)).norm(), 1e-15);
  // Body rotated 90° about z: the camera offset along body x lands on world y.
  EXPECT_LT((f.poses[1].T_w_c.translation() - Vec3(1, 2.1, 3)).norm(), 1e-12);
}

TEST(EurocGroundTruth, SortsAndKeepsFirstOfRepeatedStampsAndRejectsShortLines) {
  const std::string dup = WriteFile("euroc_dup", "dup.csv",
                                    "#t\n200,2,0,0,1,0,0,0\n100,1,0,0,1,0,0,0\n"
                                    "100,9,0,0,1,0,0,0\n");
  const TrajectoryFile f = ReadEurocGroundTruth(dup);
  ASSERT_EQ(f.poses.size(), 2u);
  EXPECT_EQ(f.poses[0].T_w_c.translation().x(), 1.0);
  EXPECT_EQ(f.poses[1].T_w_c.translation().x(), 2.0);
  ASSERT_EQ(f.warnings.size(), 2u);
  EXPECT_EQ(f.warnings[0].rfind(dup + ":3: timestamp 100 comes before 200", 0), 0u)
      << f.warnings[0];
  EXPECT_EQ(f.warnings[1].rfind(dup + ":4: timestamp 100 repeats line 3", 0), 0u) << f.warnings[1];
  const std::string shrt = WriteFile("euroc_bad2", "short.csv", "100,0,0,0,1,0,0\n");
  ExpectInputError([&] { ReadEurocGroundTruth(shrt); }, shrt, 1, "at least 8 fields");
}

// Found by fuzzing: components of ~1e154 and above overflow the quaternion's norm, which made
// the normalised rotation NaN; TUM and EuRoC readers must reject them with the line.
TEST(TrajectoryQuaternions, OverflowingComponentsAreRejectedNotNaN) {
  const std::string tum =
      WriteFile("quat_overflow_tum", "t.txt", "0 0 0 0 0 0 0 1\n1 0 0 0 1e200 0 0 1\n");
  ExpectInputError([&] { ReadTumTrajectory(tum); }, tum, 2, "too large");
  const std::string csv =
      WriteFile("quat_overflow_euroc", "gt.csv", "100,0,0,0,1,0,0,0\n200,0,0,0,1,0,-1e300,0\n");
  ExpectInputError([&] { ReadEurocGroundTruth(csv); }, csv, 2, "too large");
  // Large but representable components are a valid (unnormalised) quaternion.
  const std::string big = WriteFile("quat_big_tum", "t.txt", "0 0 0 0 0 0 1e150 1e150\n");
  const TrajectoryFile f = ReadTumTrajectory(big);
  EXPECT_NEAR(f.poses[0].T_w_c.so3().quaternion().norm(), 1.0, 1e-12);
}

TEST(TrajectoryFormat, GuessesFromExtensionAndColumns) {
  const auto root = ScratchDir("guess");
  const std::string tum = (root / "a.txt").string();
  const std::string kitti = (root / "b.txt").string();
  std::ofstream(tum) << "# c\n1 0 0 0 0 0 0 1\n";
  std::ofstream(kitti) << "1 0 0 0 0 1 0 0 0 0 1 0\n";
  EXPECT_EQ(GuessTrajectoryFormat(tum), TrajectoryFormat::kTum);
  EXPECT_EQ(GuessTrajectoryFormat(kitti), TrajectoryFormat::kKitti);
  EXPECT_EQ(GuessTrajectoryFormat((root / "gt.csv").string()), TrajectoryFormat::kEuroc);
  EXPECT_EQ(ParseTrajectoryFormat("kitti"), TrajectoryFormat::kKitti);
  EXPECT_THROW(ParseTrajectoryFormat("bag"), InputError);
}

TEST(RealTrajectoryFiles, ReadEvoTestData) {
  RSSLAM_REQUIRE_DATA("trajectory-eval-data/evo-testdata");
  const auto dir = testing::SharedDataDir() / "trajectory-eval-data" / "evo-testdata";
  const TrajectoryFile gt = ReadTumTrajectory((dir / "freiburg1_xyz-groundtruth.txt").string());
  EXPECT_EQ(gt.poses.size(), 3000u);
  const TrajectoryFile kitti =
      ReadKittiPoses((dir / "KITTI_00_gt.txt").string(), (dir / "KITTI_00_gt_times.txt").string());
  EXPECT_EQ(kitti.poses.size(), 4541u);
  EXPECT_NEAR(kitti.poses[2].t, 0.2073381, 1e-12);
  const TrajectoryFile euroc = ReadEurocGroundTruth((dir / "V102_groundtruth.csv").string());
  EXPECT_GT(euroc.poses.size(), 1000u);
  EXPECT_NEAR(euroc.poses[0].T_w_c.translation().x(), 0.515356, 1e-12);
  // evo's V102.txt repeats four stamps (lines 433, 684, 736, 788): read, each one warned.
  const TrajectoryFile v102 = ReadTumTrajectory((dir / "V102.txt").string());
  ASSERT_EQ(v102.warnings.size(), 4u);
  EXPECT_NE(v102.warnings[0].find("V102.txt:433: timestamp"), std::string::npos);
  // TUM's own fr2_desk ground truth repeats 1311868229.576 (lines 10862 and 10863).
  const std::string fr2 = (dir / "fr2_desk_groundtruth.txt").string();
  const TrajectoryFile desk = ReadTumTrajectory(fr2);
  ASSERT_EQ(desk.warnings.size(), 1u);
  EXPECT_EQ(desk.warnings[0].rfind(fr2 + ":10863: timestamp 1311868229.576 repeats line 10862", 0),
            0u)
      << desk.warnings[0];
  for (size_t i = 1; i < desk.poses.size(); ++i) ASSERT_LT(desk.poses[i - 1].t, desk.poses[i].t);
}

}  // namespace
}  // namespace rsslam
