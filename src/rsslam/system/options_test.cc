// SystemOptions::KeyframeSelection: each back end makes keyframes at its own density unless the
// user gives a threshold, and the residual rule is the window's unless the user gives a factor.
#include "rsslam/system/options.h"

#include <gtest/gtest.h>

namespace rsslam::system {
namespace {

TEST(SystemOptions, TheKeyframeThresholdIsTheBackEndsUnlessOneIsGiven) {
  SystemOptions o;
  ASSERT_EQ(o.keyframes.threshold, 0.0f);
  o.backend = Backend::kFilter;
  EXPECT_EQ(o.KeyframeSelection().threshold, 1.0f);
  o.backend = Backend::kWindow;
  EXPECT_EQ(o.KeyframeSelection().threshold, 0.25f);
  o.keyframes.threshold = 0.7f;
  EXPECT_EQ(o.KeyframeSelection().threshold, 0.7f);
  o.backend = Backend::kFilter;
  EXPECT_EQ(o.KeyframeSelection().threshold, 0.7f);
  // The score's weights are the user's in every case.
  o.keyframes.dist_weight = 2.0f;
  EXPECT_EQ(o.KeyframeSelection().dist_weight, 2.0f);
}

TEST(SystemOptions, TheResidualKeyframeRuleIsTheWindowsUnlessAFactorIsGiven) {
  SystemOptions o;
  ASSERT_EQ(o.keyframes.cost_factor, 0.0f);
  o.backend = Backend::kFilter;
  EXPECT_EQ(o.KeyframeSelection().cost_factor, 0.0f);  // LSD-SLAM's rule alone
  o.backend = Backend::kWindow;
  EXPECT_EQ(o.KeyframeSelection().cost_factor, 3.0f);
  o.keyframes.cost_factor = 5.0f;
  EXPECT_EQ(o.KeyframeSelection().cost_factor, 5.0f);
  o.backend = Backend::kFilter;
  EXPECT_EQ(o.KeyframeSelection().cost_factor, 5.0f);
}

}  // namespace
}  // namespace rsslam::system
