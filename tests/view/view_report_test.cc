// The report's data: frames.csv and keyframe bookkeeping, the encodings view.js decodes, the
// alignment of a run to its ground truth, and the files a report folder gets.
#include "view_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include "rsslam/eval/evaluate.h"
#include "rsslam/io/trajectory_io.h"
#include "rsslam/util/error.h"
#include "support/test_paths.h"
#include "view_json.h"
#include "view_run.h"

namespace rsslam::app {
namespace {

namespace fs = std::filesystem;

std::string Decode64(const std::string& text) {
  std::string out;
  int bits = 0;
  uint32_t acc = 0;  // the last 24 bits read (no more are ever needed)
  for (char c : text) {
    const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const char* p = std::strchr(digits, c);
    if (c == '=' || !p) continue;
    acc = ((acc << 6) | static_cast<uint32_t>(p - digits)) & 0xffffff;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xff));
    }
  }
  return out;
}

std::vector<float> Floats(const std::string& bytes) {
  std::vector<float> v(bytes.size() / 4);
  std::memcpy(v.data(), bytes.data(), 4 * v.size());  // little-endian host, as the writer
  return v;
}

// RFC 4648's test vectors.
TEST(ViewJson, Base64OfTheStandardVectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\x80", 3)), "/wCA");
}

TEST(ViewJson, PointsAreAShuffledSubsetMappedByTheAlignment) {
  std::vector<PlyPoint> points;
  for (int i = 0; i < 1000; ++i)
    points.push_back({float(i), 0.5f * i, -1.0f, float(i % 256), i / 100});
  const Sim3 S(SO3::Exp(Vec3(0, 0, M_PI / 2)), 2.0, Vec3(1, 2, 3));
  const nlohmann::json j = PointsJson(points, S, 300, 7);
  EXPECT_EQ(j["in_file"], 1000);
  EXPECT_EQ(j["embedded"], 300);
  const std::vector<float> xyz = Floats(Decode64(j["xyz"]));
  const std::string grey = Decode64(j["grey"]), kf = Decode64(j["keyframe"]);
  ASSERT_EQ(xyz.size(), 900u);
  ASSERT_EQ(grey.size(), 300u);
  ASSERT_EQ(kf.size(), 600u);
  std::set<int> seen;
  bool in_file_order = true;
  for (int k = 0; k < 300; ++k) {
    // Undo S to find which point this is: x = s R p + t, R a quarter turn about z.
    const Vec3 w(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]);
    const Vec3 p = S.Inverse() * w;
    const int i = static_cast<int>(std::lround(p.x()));
    ASSERT_GE(i, 0);
    ASSERT_LT(i, 1000);
    EXPECT_NEAR(p.y(), 0.5 * i, 1e-3);
    EXPECT_NEAR(p.z(), -1.0, 1e-4);
    EXPECT_EQ(static_cast<unsigned char>(grey[k]), i % 256);
    EXPECT_EQ(
        static_cast<unsigned char>(kf[2 * k]) | (static_cast<unsigned char>(kf[2 * k + 1]) << 8),
        i / 100);
    EXPECT_TRUE(seen.insert(i).second) << "point " << i << " twice";
    in_file_order = in_file_order && i == k;
  }
  EXPECT_FALSE(in_file_order);  // shuffled: a prefix is a sample of the whole map
  EXPECT_GT(*seen.rbegin(), 900);
  // Without keyframes in the file the page gets none.
  for (PlyPoint& p : points) p.keyframe = -1;
  EXPECT_TRUE(PointsJson(points, Sim3(), 10, 1)["keyframe"].is_null());
}

TEST(ViewJson, PosesAreTheAlignedCameras) {
  const Sim3 S(SO3::Exp(Vec3(0.1, -0.2, 0.3)), 0.5, Vec3(-1, 0, 2));
  const SE3 T(SO3::Exp(Vec3(0.3, 0.2, 0.1)), Vec3(1, 2, 3));
  const nlohmann::json j = PosesJson({{12.5, T}}, S);
  const Vec3 c = S * T.translation();
  const Eigen::Quaterniond q = (S.so3() * T.so3()).quaternion();
  EXPECT_EQ(j["t"][0], 12.5);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(j["p"][k].get<double>(), c[k], 1e-6);
  const double sign = j["q"][3].get<double>() * q.w() < 0 ? -1 : 1;
  EXPECT_NEAR(sign * j["q"][0].get<double>(), q.x(), 1e-6);
  EXPECT_NEAR(sign * j["q"][3].get<double>(), q.w(), 1e-6);
}

TEST(ViewRun, FramesCsvBadRowsNameTheLine) {
  const fs::path dir = testing::ScratchDir("view_frames_csv");
  const std::string path = (dir / "frames.csv").string();
  const std::string header =
      "index,t_s,state,keyframe_id,new_keyframe,good_fraction,final_cost,loss_reason\n";
  std::ofstream(path) << header
                      << "0,0.0,initialised,0,1,1.0,0,\n1,0.1,lost,0,0,0.1,9,too few, good\n";
  const std::vector<ViewFrame> f = ReadFramesCsv(path);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[1].state, "lost");
  EXPECT_DOUBLE_EQ(f[1].good_fraction, 0.1);
  std::ofstream(path) << header << "0,0.0,tracked,0,1,1.0\n1,abc,tracked,0,0,1.0\n";
  try {
    ReadFramesCsv(path);
    FAIL() << "accepted a bad time";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("t_s"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "frame,t\n";
  EXPECT_THROW(ReadFramesCsv(path), InputError);
}

// Keyframe ids restart after a reinitialisation; the row is found through the making frame.
TEST(ViewRun, KeyframeRowsFollowReinitialisation) {
  ViewRun run;
  for (double t : {0.0, 0.2, 0.5}) run.keyframes.push_back({t, SE3()});
  auto frame = [](int64_t i, double t, const char* state, int kf, bool made) {
    ViewFrame f;
    f.index = i;
    f.t_s = t;
    f.state = state;
    f.keyframe_id = kf;
    f.new_keyframe = made;
    return f;
  };
  // keyframes.txt after the final optimisation holds the keyframes alive at the end: the map
  // was restarted at 0.2 s (id 0 again), then keyframe 1 made at 0.5 s. Keyframe 0 of the
  // first map (made at 0.0) is gone from the file in a real run; here it is the row at 0.0.
  run.frames = {frame(0, 0.0, "initialised", 0, true), frame(1, 0.1, "tracked", 0, false),
                frame(2, 0.2, "initialised", 0, true), frame(3, 0.3, "tracked", 0, false),
                frame(4, 0.4, "lost", 0, false),       frame(5, 0.5, "tracked", 1, true),
                frame(6, 0.6, "tracked", 1, false)};
  EXPECT_EQ(KeyframeRowOfFrames(run), (std::vector<int>{0, 0, 1, 1, 1, 2, 2}));
}

TEST(ViewReport, NotARunFolderIsAnInputError) {
  const fs::path dir = testing::ScratchDir("view_not_a_run");
  ViewReportRequest request;
  request.runs.push_back({dir.string(), ""});
  request.out_dir = (dir / "report").string();
  try {
    WriteViewReport(request);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory.txt"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rsslam::app
