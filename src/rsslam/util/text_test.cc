#include "rsslam/util/text.h"

#include <gtest/gtest.h>

#include "rsslam/util/error.h"

namespace rsslam {
namespace {

TEST(SplitFields, CollapsesRepeatedWhitespaceAndCarriageReturn) {
  const auto f = SplitFields("  1.0\t 2.5   3\r");
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0], "1.0");
  EXPECT_EQ(f[2], "3");
}

TEST(SplitFields, CommaSeparatedKeepsEmptyFields) {
  const auto f = SplitFields("1,,3", /*commas=*/true);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[1], "");
}

TEST(ParseFiniteDouble, RejectsNanInfAndGarbageWithFileAndLine) {
  EXPECT_DOUBLE_EQ(ParseFiniteDouble("1e-3", "f.txt", 4, "x"), 1e-3);
  for (const char* bad : {"nan", "inf", "-inf", "1.0x", "", "abc", "1e999"}) {
    try {
      ParseFiniteDouble(bad, "f.txt", 4, "tx");
      FAIL() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "f.txt");
      EXPECT_EQ(e.line(), 4);
      EXPECT_NE(std::string(e.what()).find("f.txt:4: "), std::string::npos) << e.what();
    }
  }
}

TEST(ParseInteger, RejectsFractions) {
  EXPECT_EQ(ParseInteger("-12", "a", 1, "n"), -12);
  EXPECT_THROW(ParseInteger("1.5", "a", 1, "n"), InputError);
}

TEST(ReadLines, MissingFileIsInputErrorNamingIt) {
  try {
    ReadLines("/nonexistent/dir/file.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/file.txt"), std::string::npos);
  }
}

TEST(EditDistance, CountsInsertionsDeletionsSubstitutionsAndSwaps) {
  EXPECT_EQ(EditDistance("", ""), 0);
  EXPECT_EQ(EditDistance("abc", ""), 3);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
  EXPECT_EQ(EditDistance("widht", "width"), 1);  // a swap of neighbours is one edit
  EXPECT_EQ(EditDistance("distortion_coeficients", "distortion_coefficients"), 1);
  EXPECT_EQ(EditDistance("Crop", "crop"), 0);  // case does not count
}

TEST(ClosestWord, SuggestsOnlyPlausibleTypos) {
  const std::vector<std::string> keys = {"line_delay", "line_delay_s", "intrinsics", "resolution"};
  EXPECT_EQ(ClosestWord("line_dealy", keys), "line_delay");
  EXPECT_EQ(ClosestWord("line_delay_ss", keys), "line_delay_s");
  EXPECT_EQ(ClosestWord("intrinsic", keys), "intrinsics");
  EXPECT_EQ(ClosestWord("rostopic", keys), "");  // nothing close: no suggestion
  EXPECT_EQ(DidYouMean("resolutoin", keys), " (did you mean 'resolution'?)");
  EXPECT_EQ(DidYouMean("xyz", keys), "");
}

}  // namespace
}  // namespace rsslam
