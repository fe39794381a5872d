#include "rsslam/io/readout_check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rsslam/util/error.h"

namespace rsslam {
namespace {

using ::testing::HasSubstr;

constexpr double k30Hz = 1.0 / 30.0;

TEST(ReadoutCheck, AReadoutShorterThanTheFrameIntervalPasses) {
  EXPECT_NO_THROW(
      CheckReadoutAgainstFrameInterval({0.030, ReadoutOrigin::kFlag, "--readout"}, k30Hz, "seq"));
  // An unknown interval (one frame) checks nothing.
  EXPECT_NO_THROW(
      CheckReadoutAgainstFrameInterval({0.5, ReadoutOrigin::kFlag, "--readout"}, 0.0, "seq"));
}

// --readout 0.05 on a 30 fps sequence is the flag's fault, whatever the calibration says.
TEST(ReadoutCheck, AFlagIsBlamedAsTheFlag) {
  try {
    CheckReadoutAgainstFrameInterval({0.05, ReadoutOrigin::kFlag, "--readout"}, k30Hz, "seq/rs");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "");
    EXPECT_THAT(e.what(), HasSubstr("--readout 0.05 s"));
    EXPECT_THAT(e.what(), HasSubstr("33.3 ms"));
    EXPECT_THAT(e.what(), HasSubstr("seq/rs"));
  }
  // Equal to the interval is impossible too (no time between frames).
  EXPECT_THROW(
      CheckReadoutAgainstFrameInterval({k30Hz, ReadoutOrigin::kFlag, "--readout"}, k30Hz, "s"),
      InputError);
}

TEST(ReadoutCheck, ACalibrationIsBlamedAsItsFile) {
  try {
    CheckReadoutAgainstFrameInterval({0.040, ReadoutOrigin::kCalibration, "cam/camera.txt"}, k30Hz,
                                     "seq");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "cam/camera.txt");
    EXPECT_THAT(e.what(), HasSubstr("40.0 ms in this calibration"));
    EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("--readout")));
  }
}

TEST(ReadoutCheck, DescribeSaysWhereTheValueCameFrom) {
  EXPECT_EQ(Describe({0.03, ReadoutOrigin::kFlag, "--readout"}), "0.03 s from --readout");
  EXPECT_EQ(Describe({0.02, ReadoutOrigin::kCalibration, "c.yaml"}),
            "0.02 s from the calibration c.yaml");
  EXPECT_THAT(Describe({}), HasSubstr("global shutter"));
  EXPECT_STREQ(ToString(ReadoutOrigin::kEstimate), "estimate");
}

}  // namespace
}  // namespace rsslam
