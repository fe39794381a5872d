#include "rsslam/eval/stability.h"

#include <gtest/gtest.h>

#include <cmath>

#include "rsslam/util/error.h"

namespace rsslam::eval {
namespace {

TEST(Stability, MeanAndPopulationStdOfRunsPerSuccess) {
  // Outcomes F F S | S | F S  ->  r = {3, 1, 2}, μ = 2, σ = √(2/3)  (eqs. 3.6, 3.7).
  const StabilityStats s = StabilityFromOutcomes({false, false, true, true, false, true});
  EXPECT_EQ(s.runs_per_success, (std::vector<int>{3, 1, 2}));
  EXPECT_EQ(s.successes, 3);
  EXPECT_EQ(s.runs, 6);
  ASSERT_TRUE(s.mean_runs && s.std_runs);
  EXPECT_DOUBLE_EQ(*s.mean_runs, 2.0);
  EXPECT_DOUBLE_EQ(*s.std_runs, std::sqrt(2.0 / 3.0));
}

TEST(Stability, ZeroSuccessesLeaveMeanAndStdUndefined) {
  const StabilityStats s = StabilityFromOutcomes({false, false, false});
  EXPECT_EQ(s.successes, 0);
  EXPECT_EQ(s.runs, 3);
  EXPECT_EQ(s.runs_after_last_success, 3);
  EXPECT_FALSE(s.mean_runs.has_value());
  EXPECT_FALSE(s.std_runs.has_value());
  EXPECT_FALSE(ComputeStability({}).mean_runs.has_value());
}

TEST(Stability, EverySuccessFirstTimeHasZeroSpread) {
  const StabilityStats s = ComputeStability({1, 1, 1, 1}, 2);
  EXPECT_DOUBLE_EQ(*s.mean_runs, 1.0);
  EXPECT_DOUBLE_EQ(*s.std_runs, 0.0);
  EXPECT_EQ(s.runs, 6);
  EXPECT_THROW(ComputeStability({2, 0}), InputError);
}

}  // namespace
}  // namespace rsslam::eval
