// The full convergence-basin test: 200 random guesses up to 5 cm / 5° around the true pose; at
// least 95% converge to within 2 mm / 0.1°, and none of the others is reported tracked.
#include <gtest/gtest.h>

#include "rsslam/testing/se3_support.h"

namespace rsslam {
namespace {

TEST(SE3TrackerBasinTest, TwoHundredPerturbations) {
  int wrong_but_tracked = 0;
  EXPECT_GE(testing::BasinRun(200, &wrong_but_tracked), 190);
  EXPECT_EQ(wrong_but_tracked, 0);
}

}  // namespace
}  // namespace rsslam
