#include "rsslam/eval/association.h"

#include <gtest/gtest.h>

#include "rsslam/util/error.h"

namespace rsslam::eval {
namespace {

TEST(AssociateByTime, GreedyOnSmallestDifferenceEachPoseOnce) {
  // est 1.005 is closest to ref 1.00 (0.005) and to ref 1.01 (0.005 too): ties go to the
  // smaller reference index; ref 1.01 then takes est 1.02 (0.01). est 5.0 has no partner.
  const std::vector<double> ref{1.00, 1.01, 2.00, 3.00};
  const std::vector<double> est{1.005, 1.02, 2.019, 3.02, 5.0};
  const std::vector<Match> m = AssociateByTime(ref, est, {});
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m[0].ref, 0u);
  EXPECT_EQ(m[0].est, 0u);
  EXPECT_EQ(m[1].ref, 1u);
  EXPECT_EQ(m[1].est, 1u);
  EXPECT_EQ(m[2].ref, 2u);
  EXPECT_EQ(m[2].est, 2u);  // 0.019 < 0.02; ref 3.00 vs 3.02 is not < 0.02: no pair
}

TEST(AssociateByTime, OffsetShiftsTheEstimate) {
  const std::vector<double> ref{10.0, 11.0, 12.0};
  const std::vector<double> est{0.0, 1.0, 2.0};
  EXPECT_TRUE(AssociateByTime(ref, est, {}).empty());
  TimeAssociationOptions o;
  o.offset_s = 10.001;
  EXPECT_EQ(AssociateByTime(ref, est, o).size(), 3u);
  o.max_dt_s = -1;
  EXPECT_THROW(AssociateByTime(ref, est, o), InputError);
}

TEST(AssociateByIndex, EqualFrameNumbersOnly) {
  const std::vector<Match> m = AssociateByIndex({0, 2, 4, 6, 8}, {1, 2, 3, 6, 9});
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].ref, 1u);
  EXPECT_EQ(m[0].est, 1u);
  EXPECT_EQ(m[1].ref, 3u);
  EXPECT_EQ(m[1].est, 3u);
}

}  // namespace
}  // namespace rsslam::eval
