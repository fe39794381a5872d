// SystemOptions::KeyframeSelection: each back end has its own keyframe threshold and residual
// rule unless the user gives them.
#include "rsslam/system/options.h"

#include <gtest/gtest.h>

namespace rsslam::system {
namespace {

// An option that is the back end's own at 0 and the user's otherwise.
struct BackEndDefault {
  const char* name;
  float depth::KeyframeSelectionOptions::*field;
  float filter, window, given;
};

TEST(SystemOptions, TheKeyframeRulesAreTheBackEndsUnlessTheUserGivesThem) {
  const BackEndDefault cases[] = {
      {"threshold", &depth::KeyframeSelectionOptions::threshold, 1.0f, 0.25f, 0.7f},
      // The filter keeps LSD-SLAM's rule alone: its residual factor stays 0, none.
      {"cost_factor", &depth::KeyframeSelectionOptions::cost_factor, 0.0f, 3.0f, 5.0f}};
  for (const BackEndDefault& c : cases) {
    SCOPED_TRACE(c.name);
    SystemOptions o;
    ASSERT_EQ(o.keyframes.*c.field, 0.0f);
    o.backend = Backend::kFilter;
    EXPECT_EQ(o.KeyframeSelection().*c.field, c.filter);
    o.backend = Backend::kWindow;
    EXPECT_EQ(o.KeyframeSelection().*c.field, c.window);
    o.keyframes.*c.field = c.given;
    EXPECT_EQ(o.KeyframeSelection().*c.field, c.given);
    o.backend = Backend::kFilter;
    EXPECT_EQ(o.KeyframeSelection().*c.field, c.given);
  }
  // The score's weights are the user's in every case.
  SystemOptions o;
  o.keyframes.dist_weight = 2.0f;
  EXPECT_EQ(o.KeyframeSelection().dist_weight, 2.0f);
}

}  // namespace
}  // namespace rsslam::system
