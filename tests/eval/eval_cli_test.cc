// `rsslam eval` through the command line: files in, table / JSON / SVG out, errors with file:line.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "rsslam/geometry/sim3.h"
#include "rsslam/io/trajectory_io.h"
#include "support/cli.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using testing::CliResult;
using testing::ReadText;

CliResult RunEval(const std::string& args) { return testing::RunCli("eval " + args); }

SE3 Pose(double t) {
  return SE3(SO3::Exp(Vec3(0.1 * std::sin(t), 0.2 * std::cos(0.5 * t), 0.3 * t)),
             Vec3(3 * std::cos(0.4 * t), 2 * std::sin(0.4 * t), 0.5 * std::sin(1.3 * t)));
}

// Writes a reference and an estimate that is the reference seen through a Sim(3).
void WriteSynthetic(const fs::path& dir, int n) {
  const Sim3 S(SO3::Exp(Vec3(0.5, -0.2, 1.0)), 0.25, Vec3(1, 2, 3));
  Trajectory gt, est;
  for (int i = 0; i < n; ++i) {
    const double t = 100.0 + 0.05 * i;
    const SE3 T = Pose(t);
    gt.push_back({t, T});
    est.push_back({t + 0.004, SE3(S.so3() * T.so3(), S * T.translation())});
  }
  WriteTumTrajectory((dir / "gt.txt").string(), gt);
  WriteTumTrajectory((dir / "est.txt").string(), est);
}

TEST(EvalCli, AlignsASim3TransformedEstimateAndWritesJsonAndSvg) {
  const fs::path dir = testing::ScratchDir("eval_cli_sim3");
  WriteSynthetic(dir, 200);
  const std::string gt = (dir / "gt.txt").string(), est = (dir / "est.txt").string();
  const CliResult r =
      RunEval("--gt '" + gt + "' --est '" + est + "' '" + est + "' --json '" +
              (dir / "r.json").string() + "' --plot '" + (dir / "p.svg").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // One table row per estimate.
  size_t rows = 0;
  for (size_t p = r.out.find("est.txt"); p != std::string::npos; p = r.out.find("est.txt", p + 1)) {
    ++rows;
  }
  EXPECT_EQ(rows, 2u) << r.out;
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir / "r.json"));
  ASSERT_EQ(j["results"].size(), 2u);
  const auto& res = j["results"][0];
  EXPECT_EQ(res["pairs"], 200);
  EXPECT_EQ(res["alignment"]["kind"], "sim3");
  EXPECT_NEAR(res["alignment"]["scale"].get<double>(), 4.0, 1e-9);
  EXPECT_LT(res["ate_translation_m"]["max"].get<double>(), 1e-9);
  EXPECT_LT(res["hedborg"]["per_length_m"].get<double>(), 1e-9);
  EXPECT_EQ(res["rpe"]["translation_m"]["n"].get<int>(), res["rpe"]["pairs"].get<int>());
  EXPECT_EQ(res["per_pair"]["error_m"].size(), 200u);
  const std::string svg = ReadText(dir / "p.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  size_t lines = 0;
  for (size_t p = svg.find("<polyline"); p != std::string::npos; p = svg.find("<polyline", p + 1)) {
    ++lines;
  }
  EXPECT_EQ(lines, 1u + 2u * 2u);  // reference + (top view, error) per estimate
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  // Plain decimal coordinates only (a stream left in another format once wrote "5.6e+02").
  EXPECT_EQ(svg.find("e+0"), std::string::npos);
  EXPECT_NE(svg.find(">reference gt.txt<"), std::string::npos);
}

// Rows tell several trajectory.txt apart by their folders, or by --label.
TEST(EvalCli, RowLabelsTellTrajectoriesOfOneNameApart) {
  const fs::path dir = testing::ScratchDir("eval_cli_labels");
  WriteSynthetic(dir, 50);
  for (const char* run : {"off", "rectify"}) {
    fs::create_directories(dir / run);
    fs::copy_file(dir / "est.txt", dir / run / "trajectory.txt");
  }
  const std::string gt = (dir / "gt.txt").string();
  const std::string off = (dir / "off" / "trajectory.txt").string();
  const std::string rect = (dir / "rectify" / "trajectory.txt").string();
  CliResult r = RunEval("--gt '" + gt + "' --est '" + off + "' '" + rect + "' --json '" +
                        (dir / "r.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\noff/trajectory.txt "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\nrectify/trajectory.txt "), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir / "r.json"));
  EXPECT_EQ(j["results"][1]["label"], "rectify/trajectory.txt");
  EXPECT_EQ(j["results"][1]["estimate"], rect);
  // Three of one name: each row says its folder, the last one too.
  fs::create_directories(dir / "aware");
  fs::copy_file(dir / "est.txt", dir / "aware" / "trajectory.txt");
  r = RunEval("--gt '" + gt + "' --est '" + off + "' '" + rect + "' '" +
              (dir / "aware" / "trajectory.txt").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\nrectify/trajectory.txt "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\naware/trajectory.txt "), std::string::npos) << r.out;
  r = RunEval("--gt '" + gt + "' --est '" + off + "' '" + rect + "' --label RS/off RS/rectify");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\nRS/rectify "), std::string::npos) << r.out;
  r = RunEval("--gt '" + gt + "' --est '" + off + "' '" + rect + "' --label one");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("one --label per --est"), std::string::npos) << r.err;
}

TEST(EvalCli, WithoutAlignmentTheSameFilesDisagree) {
  const fs::path dir = testing::ScratchDir("eval_cli_none");
  WriteSynthetic(dir, 100);
  const CliResult r =
      RunEval("--gt '" + (dir / "gt.txt").string() + "' --est '" + (dir / "est.txt").string() +
              "' --align none --json '" + (dir / "r.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir / "r.json"));
  EXPECT_GT(j["results"][0]["ate_translation_m"]["rmse"].get<double>(), 0.5);
}

TEST(EvalCli, BadFilesFailWithFileAndLine) {
  const fs::path dir = testing::ScratchDir("eval_cli_bad");
  WriteSynthetic(dir, 50);
  const std::string gt = (dir / "gt.txt").string();
  const std::string nan = (dir / "nan.txt").string();
  std::ofstream(nan) << "1 0 0 0 0 0 0 1\n2 nan 0 0 0 0 0 1\n";
  CliResult r = RunEval("--gt '" + nan + "' --est '" + gt + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(nan + ":2:"), std::string::npos) << r.err;

  // Two poses in common with the reference: not enough to compare.
  const std::string few = (dir / "few.txt").string();
  std::ofstream(few) << "100.0 0 0 0 0 0 0 1\n100.05 1 0 0 0 0 0 1\n500 1 1 0 0 0 0 1\n";
  r = RunEval("--gt '" + gt + "' --est '" + few + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(few + ": expected at least 3 poses"), std::string::npos) << r.err;

  r = RunEval("--gt '" + gt + "' --est '" + gt + "' --plot '" + (dir / "p.png").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(".svg"), std::string::npos) << r.err;

  r = RunEval("--gt '" + gt + "' --est '" + gt + "' --align affine");
  EXPECT_NE(r.exit_code, 0);
}

// A repeated reference stamp is a warning naming file and line; the first line is used.
TEST(EvalCli, RepeatedStampWarnsAndKeepsTheFirstLine) {
  const fs::path dir = testing::ScratchDir("eval_cli_dup");
  WriteSynthetic(dir, 60);
  const std::string gt = (dir / "gt.txt").string(), dup = (dir / "dup.txt").string();
  // The reference with line 11 (the 10th pose) repeated, the copy displaced by 5 m.
  std::istringstream in(ReadText(gt));
  std::ofstream out(dup);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    out << line << "\n";
    if (n == 11) {
      std::istringstream f(line);
      double t, x;
      f >> t >> x;
      std::string rest;
      std::getline(f, rest);
      out << std::setprecision(17) << t << ' ' << x + 5.0 << rest << "\n";
    }
  }
  out.close();
  const CliResult r = RunEval("--gt '" + dup + "' --est '" + (dir / "est.txt").string() +
                              "' --json '" + (dir / "r.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("rsslam: warning: " + dup + ":12: timestamp"), std::string::npos) << r.err;
  const auto res = nlohmann::json::parse(ReadText(dir / "r.json"))["results"][0];
  EXPECT_EQ(res["pairs"], 60);
  EXPECT_LT(res["ate_translation_m"]["max"].get<double>(), 1e-9);  // the displaced copy unused
}

// TUM's fr2_desk ground truth repeats a stamp at line 10863; eval reads it (with a warning) and
// gives the Sim(3) ATE of the reference computation in eval_real_data_test.cc.
TEST(EvalCli, Fr2DeskOrbKeyframesSim3AteThroughTheCommandLine) {
  RSSLAM_REQUIRE_DATA("trajectory-eval-data/evo-testdata");
  const fs::path dir = testing::ScratchDir("eval_cli_fr2_desk");
  const fs::path data = testing::SharedDataDir() / "trajectory-eval-data" / "evo-testdata";
  const CliResult r = RunEval("--gt '" + (data / "fr2_desk_groundtruth.txt").string() +
                              "' --est '" + (data / "fr2_desk_ORB_kf_mono.txt").string() +
                              "' --json '" + (dir / "r.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("fr2_desk_groundtruth.txt:10863: timestamp 1311868229.576 repeats"),
            std::string::npos)
      << r.err;
  const auto res = nlohmann::json::parse(ReadText(dir / "r.json"))["results"][0];
  EXPECT_EQ(res["pairs"], 122);
  EXPECT_NEAR(res["alignment"]["scale"].get<double>(), 2.228343751, 1e-6);
  EXPECT_NEAR(res["ate_translation_m"]["rmse"].get<double>(), 0.007899783, 1e-8);
}

TEST(EvalCli, EurocGroundTruthWithBodyToCamera) {
  // The reference is the body (IMU) in EuRoC csv; the estimate is of the camera, 10 cm ahead of
  // the body and rotated: only with --body-to-cam do the two agree.
  const fs::path dir = testing::ScratchDir("eval_cli_euroc");
  const SE3 T_b_c(SO3::Exp(Vec3(0.0, 0.3, 1.2)), Vec3(0.1, 0.02, -0.03));
  std::ofstream csv(dir / "gt.csv");
  csv << "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],"
         "q_RS_z []\n";
  csv << std::setprecision(17);
  Trajectory est;
  for (int i = 0; i < 300; ++i) {
    const long long ns = 1403715524000000000LL + 5000000LL * i;
    const SE3 T_w_b = Pose(0.005 * i * 10);
    const Eigen::Quaterniond& q = T_w_b.so3().quaternion();
    const Vec3& t = T_w_b.translation();
    csv << ns << ',' << t.x() << ',' << t.y() << ',' << t.z() << ',' << q.w() << ',' << q.x() << ','
        << q.y() << ',' << q.z() << "\n";
    est.push_back(
        {static_cast<double>(ns / 1000000000LL) + (ns % 1000000000LL) * 1e-9, T_w_b * T_b_c});
  }
  csv.close();
  WriteTumTrajectory((dir / "est.txt").string(), est);
  const std::string base = "--gt '" + (dir / "gt.csv").string() + "' --est '" +
                           (dir / "est.txt").string() + "' --align se3 --json '" +
                           (dir / "r.json").string() + "'";
  CliResult r = RunEval(base);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double without =
      nlohmann::json::parse(ReadText(dir / "r.json"))["results"][0]["ate_translation_m"]["rmse"]
          .get<double>();
  EXPECT_GT(without, 0.01);
  const Eigen::Quaterniond q = T_b_c.so3().quaternion();
  std::ostringstream flag;
  flag << std::setprecision(17) << " --body-to-cam '" << T_b_c.translation().x() << ' '
       << T_b_c.translation().y() << ' ' << T_b_c.translation().z() << ' ' << q.x() << ' ' << q.y()
       << ' ' << q.z() << ' ' << q.w() << "'";
  r = RunEval(base + flag.str());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto res = nlohmann::json::parse(ReadText(dir / "r.json"))["results"][0];
  EXPECT_EQ(res["pairs"], 300);
  EXPECT_LT(res["ate_translation_m"]["max"].get<double>(), 1e-9);
}

TEST(EvalCli, Kitti00OrbMatchesEvoThroughTheCommandLine) {
  RSSLAM_REQUIRE_DATA("trajectory-eval-data/evo-testdata");
  const fs::path dir = testing::ScratchDir("eval_cli_kitti");
  const fs::path data = testing::SharedDataDir() / "trajectory-eval-data" / "evo-testdata";
  const CliResult r = RunEval("--gt '" + (data / "KITTI_00_gt.txt").string() + "' --est '" +
                              (data / "KITTI_00_ORB.txt").string() + "' --align se3 --json '" +
                              (dir / "r.json").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("association index"), std::string::npos) << r.out;  // no times: by index
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir / "r.json"));
  const auto& ate = j["results"][0]["ate_translation_m"];
  EXPECT_NEAR(ate["rmse"].get<double>(), 1.303450, 1e-5);
  EXPECT_NEAR(ate["max"].get<double>(), 3.587949, 1e-5);
}

}  // namespace
}  // namespace rsslam
