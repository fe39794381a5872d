#include "rsslam/io/dataset_lists.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "rsslam/util/error.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

using ::testing::HasSubstr;

template <typename Parse>
void ExpectError(Parse parse, const std::string& text, int line, const std::string& what) {
  std::istringstream in(text);
  try {
    parse(in, "list.txt");
    FAIL() << "accepted:\n" << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "list.txt");
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_THAT(e.what(), HasSubstr(what));
    EXPECT_THAT(e.what(), HasSubstr("list.txt:" + std::to_string(line) + ": "));
  }
}

std::vector<TimesTxtEntry> Times(const std::string& text) {
  std::istringstream in(text);
  return ParseTimesTxt(in, "times.txt");
}

TEST(ParseTimesTxt, MonoVoLayoutWithExposure) {
  const auto e = Times("00000 1.2345 10.0\n00001 1.2845 12.5\n");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].id, "00000");
  EXPECT_DOUBLE_EQ(e[0].t_s, 1.2345);
  EXPECT_DOUBLE_EQ(e[1].exposure_ms, 12.5);
  EXPECT_EQ(e[1].line, 2);
}

TEST(ParseTimesTxt, SimulatorIndexTimestampLayout) {
  const auto e = Times("0 0.000\n1 0.050\n2 0.100\n");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[2].id, "2");
  EXPECT_DOUBLE_EQ(e[2].t_s, 0.1);
  EXPECT_EQ(e[2].exposure_ms, -1);
}

TEST(ParseTimesTxt, PlainTimestampPerLineSkipsCommentsBlankLinesAndCr) {
  const auto e = Times("# stamps\r\n0.5\r\n\r\n   0.75  \r\n# end\n1.0");
  ASSERT_EQ(e.size(), 3u);
  EXPECT_TRUE(e[0].id.empty());
  EXPECT_DOUBLE_EQ(e[1].t_s, 0.75);
  EXPECT_EQ(e[1].line, 4);
  EXPECT_EQ(e[2].line, 6);
}

TEST(ParseTimesTxt, RejectsBadLinesWithTheirLineNumber) {
  ExpectError(ParseTimesTxt, "0 0.1\n1 nan\n", 2, "finite number");
  ExpectError(ParseTimesTxt, "0 0.1\n1 inf\n", 2, "finite number");
  ExpectError(ParseTimesTxt, "0 0.1\n1 0.2x\n", 2, "expected a number");
  ExpectError(ParseTimesTxt, "0 0.1\n1 0.1\n", 2, "duplicated timestamp");
  ExpectError(ParseTimesTxt, "0 0.2\n\n1 0.1\n", 3, "timestamps go back");
  ExpectError(ParseTimesTxt, "0 0.1\n1 0.2 3.0\n", 2, "expected 2 fields as on line 1");
  ExpectError(ParseTimesTxt, "0 0.1 1 2\n", 1, "found 4 fields");
  ExpectError(ParseTimesTxt, "a 0.1\na 0.2\n", 2, "already listed at line 1");
  ExpectError(ParseTimesTxt, "-0.5\n", 1, "non-negative timestamp");
  ExpectError(ParseTimesTxt, "0 0.1 -3\n", 1, "non-negative exposure");
}

TEST(ParseRgbTxt, TumHeaderAndLines) {
  std::istringstream in(
      "# color images\n# file: 'x.bag'\n# timestamp filename\n"
      "1341841873.273798 rgb/1341841873.273798.png\n1341841873.305888 rgb/1341841873.305888.png\n");
  const auto e = ParseRgbTxt(in, "rgb.txt");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_DOUBLE_EQ(e[0].t_s, 1341841873.273798);
  EXPECT_EQ(e[0].relative_path, "rgb/1341841873.273798.png");
  EXPECT_EQ(e[1].line, 5);
}

TEST(ParseRgbTxt, RejectsBadLines) {
  ExpectError(ParseRgbTxt, "1.0 a.png\n2.0\n", 2, "expected 'timestamp filename'");
  ExpectError(ParseRgbTxt, "1.0 a.png extra\n", 1, "found 3 fields");
  ExpectError(ParseRgbTxt, "x a.png\n", 1, "expected a number");
  ExpectError(ParseRgbTxt, "1.0 a.png\n0.5 b.png\n", 2, "timestamps go back");
  ExpectError(ParseRgbTxt, "1.0 a.png\n2.0 a.png\n", 2, "'a.png' is already listed at line 1");
  ExpectError(ParseRgbTxt, "nan a.png\n", 1, "finite");
}

TEST(ParseAslCameraCsv, HeaderNanosecondsAndSpaces) {
  std::istringstream in(
      "#timestamp [ns],filename\r\n1403715273262142976,1403715273262142976.png\r\n"
      "1403715273312143104, 1403715273312143104.png\r\n");
  const auto e = ParseAslCameraCsv(in, "data.csv");
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].t_ns, 1403715273262142976LL);
  EXPECT_NEAR(e[0].t_s, 1403715273.262142976, 1e-6);
  EXPECT_EQ(e[1].filename, "1403715273312143104.png");
  EXPECT_NEAR(e[1].t_s - e[0].t_s, 0.050000128, 1e-6);
  EXPECT_EQ(e[1].line, 3);
}

TEST(ParseAslCameraCsv, RejectsBadLines) {
  ExpectError(ParseAslCameraCsv, "#h\n1.5e9,a.png\n", 2, "integer nanoseconds");
  ExpectError(ParseAslCameraCsv, "#h\n100,a.png\n100,b.png\n", 3, "duplicated timestamp");
  ExpectError(ParseAslCameraCsv, "#h\n200,a.png\n100,b.png\n", 3, "timestamps go back");
  ExpectError(ParseAslCameraCsv, "#h\n100\n", 2, "expected 'timestamp_ns,filename'");
  ExpectError(ParseAslCameraCsv, "#h\n100,,a.png\n", 2, "found 3 fields");
  ExpectError(ParseAslCameraCsv, "#h\n-100,a.png\n", 2, "non-negative");
  ExpectError(ParseAslCameraCsv, "#h\n99999999999999999999,a.png\n", 2, "integer");
}

// The committed fixtures are the seed corpus for the fuzzers too; each must parse.
TEST(DatasetListFixtures, CommittedExamplesParse) {
  const auto dir = testing::SourceDir() / "tests" / "fixtures" / "datasets";
  std::ifstream times((dir / "times_monovo.txt").string());
  EXPECT_EQ(ParseTimesTxt(times, "times_monovo.txt").size(), 4u);
  std::ifstream rgb((dir / "rgb.txt").string());
  EXPECT_EQ(ParseRgbTxt(rgb, "rgb.txt").size(), 3u);
  std::ifstream csv((dir / "asl_data.csv").string());
  EXPECT_EQ(ParseAslCameraCsv(csv, "asl_data.csv").size(), 3u);
}

}  // namespace
}  // namespace rsslam
