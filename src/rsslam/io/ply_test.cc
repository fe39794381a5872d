#include "rsslam/io/ply.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "rsslam/util/error.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::vector<std::string> kExpectedHeaderTail = {"comment rsslam semi-dense point cloud",
                                                      "element vertex 4",
                                                      "property float x",
                                                      "property float y",
                                                      "property float z",
                                                      "property uchar red",
                                                      "property uchar green",
                                                      "property uchar blue",
                                                      "property float intensity",
                                                      "property int keyframe",
                                                      "end_header"};

std::vector<PlyPoint> SamplePoints() {
  return {{1.5f, -2.25f, 3.0f, 0.0f, 0},       {0.1f, 0.2f, 0.3f, 127.4f, 7},
          {-1e-3f, 1e4f, 7.0f, 300.0f, 70000},  // colour clamps to 255, intensity kept
          {NAN, 0.0f, 0.0f, 10.0f, 1},          // dropped
          {5.0f, 6.0f, 7.0f, -5.0f},            // colour clamps to 0; keyframe unknown (-1)
          {1.0f, 1.0f, 1.0f, INFINITY, 2}};     // dropped
}

void ExpectSameFinitePoints(const std::vector<PlyPoint>& read) {
  const std::vector<PlyPoint> in = SamplePoints();
  const std::vector<PlyPoint> want = {in[0], in[1], in[2], in[4]};
  ASSERT_EQ(read.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(read[i].x, want[i].x) << i;  // float round trip is exact in both formats
    EXPECT_EQ(read[i].y, want[i].y) << i;
    EXPECT_EQ(read[i].z, want[i].z) << i;
    EXPECT_EQ(read[i].intensity, want[i].intensity) << i;
    EXPECT_EQ(read[i].keyframe, want[i].keyframe) << i;
  }
}

TEST(Ply, BinaryLittleEndianRoundTripAndLayout) {
  const fs::path dir = testing::ScratchDir("ply_binary");
  const fs::path path = dir / "cloud.ply";
  EXPECT_EQ(WritePly(path.string(), SamplePoints()), 4);
  EXPECT_FALSE(fs::exists(path.string() + ".partial"));
  const PlyCloud cloud = ReadPly(path.string());
  EXPECT_EQ(cloud.format, PlyFormat::kBinaryLittleEndian);
  ASSERT_EQ(cloud.header_lines.size(), 2 + kExpectedHeaderTail.size());
  EXPECT_EQ(cloud.header_lines[0], "ply");
  EXPECT_EQ(cloud.header_lines[1], "format binary_little_endian 1.0");
  for (size_t i = 0; i < kExpectedHeaderTail.size(); ++i) {
    EXPECT_EQ(cloud.header_lines[2 + i], kExpectedHeaderTail[i]);
  }
  ExpectSameFinitePoints(cloud.points);

  // The raw bytes: header, then 4 x (3 floats + 3 uchar + 1 float + 1 int) = 23 bytes per vertex.
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t data_start = bytes.find("end_header\n") + std::strlen("end_header\n");
  ASSERT_EQ(bytes.size() - data_start, 4u * 23u);
  // x of the first vertex, 1.5f = 0x3FC00000, little-endian.
  EXPECT_EQ(static_cast<unsigned char>(bytes[data_start + 0]), 0x00);
  EXPECT_EQ(static_cast<unsigned char>(bytes[data_start + 2]), 0xC0);
  EXPECT_EQ(static_cast<unsigned char>(bytes[data_start + 3]), 0x3F);
  // Grey colours: vertex 1 -> 127, vertex 2 -> 255 (clamped), vertex 3 -> 0 (clamped).
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(static_cast<unsigned char>(bytes[data_start + 23 * 1 + 12 + c]), 127);
    EXPECT_EQ(static_cast<unsigned char>(bytes[data_start + 23 * 2 + 12 + c]), 255);
    EXPECT_EQ(static_cast<unsigned char>(bytes[data_start + 23 * 3 + 12 + c]), 0);
  }
  // keyframe 70000 = 0x00011170 little-endian after the intensity; -1 is 0xFFFFFFFF.
  EXPECT_EQ(static_cast<unsigned char>(bytes[data_start + 23 * 2 + 19]), 0x70);
  EXPECT_EQ(static_cast<unsigned char>(bytes[data_start + 23 * 2 + 20]), 0x11);
  EXPECT_EQ(static_cast<unsigned char>(bytes[data_start + 23 * 2 + 21]), 0x01);
  EXPECT_EQ(static_cast<unsigned char>(bytes[data_start + 23 * 3 + 22]), 0xFF);
}

TEST(Ply, AsciiRoundTripAndText) {
  std::ostringstream out;
  EXPECT_EQ(WritePly(out, SamplePoints(), PlyFormat::kAscii), 4);
  const std::string text = out.str();
  EXPECT_THAT(text, HasSubstr("ply\nformat ascii 1.0\n"));
  EXPECT_THAT(text, HasSubstr("end_header\n1.5 -2.25 3 0 0 0 0 0\n"));
  EXPECT_THAT(text, HasSubstr(" 255 255 255 300 70000\n"));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("nan")));
  EXPECT_THAT(text, ::testing::Not(HasSubstr("inf")));
  std::istringstream in(text);
  const PlyCloud cloud = ParsePly(in, "cloud.ply");
  EXPECT_EQ(cloud.format, PlyFormat::kAscii);
  EXPECT_EQ(cloud.vertex_properties, (std::vector<std::string>{"x", "y", "z", "red", "green",
                                                               "blue", "intensity", "keyframe"}));
  ExpectSameFinitePoints(cloud.points);
}

// Regression (found by fuzz_ply): FLT_MAX printed with 9 digits is 3.40282347e+38, above
// FLT_MAX as a double; the reader rejected the writer's own ASCII file as "out of float range".
TEST(Ply, AsciiRoundTripOfExtremeFloats) {
  const float kMax = std::numeric_limits<float>::max();
  const float kDenormal = std::numeric_limits<float>::denorm_min();
  const std::vector<PlyPoint> points = {{kMax, -kMax, kDenormal, kMax},
                                        {std::numeric_limits<float>::min(), -0.0f, 1e-30f, 0}};
  std::stringstream out;
  ASSERT_EQ(WritePly(out, points, PlyFormat::kAscii), 2);
  EXPECT_THAT(out.str(), HasSubstr("3.40282347e+38 -3.40282347e+38 "));
  const PlyCloud cloud = ParsePly(out, "extreme.ply");
  ASSERT_EQ(cloud.points.size(), 2u);
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(cloud.points[i].x, points[i].x);
    EXPECT_EQ(cloud.points[i].y, points[i].y);
    EXPECT_EQ(cloud.points[i].z, points[i].z);
    EXPECT_EQ(cloud.points[i].intensity, points[i].intensity);
  }
  // Beyond the rounding limit is still rejected.
  std::istringstream too_big(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\nproperty double y\n"
      "property double z\nend_header\n3.4028236e38 0 0\n");
  EXPECT_THROW(ParsePly(too_big, "big.ply"), InputError);
}

TEST(Ply, ReadsOtherToolsLayouts) {
  // Big-endian doubles with colour only (intensity from BT.601 grey), and a face element after.
  std::string big =
      "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty double x\n"
      "property double y\nproperty double z\nproperty uchar red\nproperty uchar green\n"
      "property uchar blue\nelement face 0\nproperty list uchar int vertex_indices\n"
      "end_header\n";
  const double xyz[3] = {1.0, -2.0, 0.5};
  for (double v : xyz) {
    unsigned char b[8];
    std::memcpy(b, &v, 8);  // host is little-endian (x86-64): reverse for big-endian
    for (int i = 7; i >= 0; --i) big.push_back(static_cast<char>(b[i]));
  }
  big += std::string{static_cast<char>(100), static_cast<char>(50), static_cast<char>(200)};
  std::istringstream in(big);
  const PlyCloud cloud = ParsePly(in, "big.ply");
  ASSERT_EQ(cloud.points.size(), 1u);
  EXPECT_EQ(cloud.points[0].y, -2.0f);
  EXPECT_NEAR(cloud.points[0].intensity, 0.299 * 100 + 0.587 * 50 + 0.114 * 200, 1e-4);
}

TEST(Ply, RejectsBadFilesWithLine) {
  auto expect_error = [](const std::string& text, int line, const std::string& what) {
    std::istringstream in(text);
    try {
      ParsePly(in, "bad.ply");
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_THAT(e.what(), HasSubstr(what));
    }
  };
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n";
  expect_error("plx\n", 1, "expected 'ply'");
  expect_error("ply\nformat binary 1.0\n", 2, "unknown PLY format");
  expect_error("ply\nformat ascii 1.0\nelement vertex -3\n", 3, "non-negative");
  expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", 4, "end_header");
  expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n", 5,
               "x, y and z");
  expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar int x\n", 4, "list");
  expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\n", 4, "scalar type");
  expect_error(head + "1 2 3\n1 2\n", 9, "expected 3 values per vertex, found 2");
  expect_error(head + "1 2 3\n1 nan 3\n", 9, "finite");
  expect_error(head + "1 2 3\n", 8, "ended after 1");
  const std::string with_keyframe =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
      "property float z\nproperty int keyframe\nend_header\n";
  expect_error(with_keyframe + "1 2 3 1.5\n", 9, "keyframe index");
  expect_error(with_keyframe + "1 2 3 -2\n", 9, "keyframe index");
  expect_error(with_keyframe + "1 2 3 1e30\n", 9, "keyframe index");
  expect_error(
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n" +
          std::string(20, '\0'),
      0, "truncated binary data");
  expect_error(
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\n"
      "property double y\nproperty double z\nend_header\n" +
          std::string(7, '\0') + std::string("\x7f", 1) + std::string(16, '\0'),
      0, "out of float range");
}

TEST(Ply, UnwritableFolderIsAnInputError) {
  const fs::path dir = testing::ScratchDir("ply_unwritable");
  const std::string path = (dir / "no_such_folder" / "cloud.ply").string();
  try {
    WritePly(path, SamplePoints());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_THAT(e.what(), HasSubstr("cannot open for writing"));
  }
}

}  // namespace
}  // namespace rsslam
