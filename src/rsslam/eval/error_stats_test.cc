#include "rsslam/eval/error_stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rsslam::eval {
namespace {

TEST(ErrorStats, NumpyDefinitions) {
  const ErrorStats s = ComputeErrorStats({3, 1, 4, 2});
  EXPECT_EQ(s.n, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);  // even count: mean of the middle two
  EXPECT_DOUBLE_EQ(s.sse, 30.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // population std (ddof = 0)
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(ComputeErrorStats({5, 1, 3}).median, 3.0);
  EXPECT_TRUE(std::isnan(ComputeErrorStats({}).rmse));
}

}  // namespace
}  // namespace rsslam::eval
