#include "rsslam/rs/readout_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "rsslam/util/error.h"

namespace rsslam::rs {
namespace {

std::vector<ReadoutCandidate> Sample(const std::vector<double>& grid, double (*f)(double)) {
  std::vector<ReadoutCandidate> c;
  for (double t : grid) c.push_back({t, f(t), 0});
  return c;
}

TEST(ReadoutSearch, GridSpansTheRangeEvenly) {
  const std::vector<double> g = ReadoutGrid(0.0, 0.03, 7);
  ASSERT_EQ(g.size(), 7u);
  EXPECT_DOUBLE_EQ(g.front(), 0.0);
  EXPECT_DOUBLE_EQ(g.back(), 0.03);
  EXPECT_NEAR(g[3], 0.015, 1e-15);
  EXPECT_THROW(ReadoutGrid(0.0, 0.03, 1), InputError);
  EXPECT_THROW(ReadoutGrid(0.02, 0.01, 5), InputError);
  EXPECT_THROW(ReadoutGrid(-0.01, 0.01, 5), InputError);
  EXPECT_THROW(ReadoutGrid(0.0, std::nan(""), 5), InputError);
}

// A quadratic score is refined to its exact minimum between grid points; an asymmetric smooth
// one to within a small fraction of the grid spacing.
TEST(ReadoutSearch, ParabolaRefinesTheBestGridPoint) {
  const auto grid = ReadoutGrid(0.0, 0.033, 7);  // spacing 5.5 ms
  const ReadoutEstimate q =
      ChooseReadout(Sample(grid, [](double t) { return 1.0 + 400.0 * (t - 0.0187) * (t - 0.0187); }));
  EXPECT_TRUE(q.refined);
  EXPECT_FALSE(q.at_grid_edge);
  EXPECT_NEAR(q.readout_s, 0.0187, 1e-12);
  const ReadoutEstimate a = ChooseReadout(
      Sample(grid, [](double t) { return 1.0 + std::pow(std::abs(t - 0.021), 1.5) * 50.0; }));
  EXPECT_NEAR(a.readout_s, 0.021, 0.0015);
  EXPECT_LT(a.contrast, 1.0);
}

TEST(ReadoutSearch, MinimumAtTheEdgeIsFlaggedAndNotExtrapolated) {
  const ReadoutEstimate e =
      ChooseReadout(Sample(ReadoutGrid(0.0, 0.03, 4), [](double t) { return 2.0 - t; }));
  EXPECT_TRUE(e.at_grid_edge);
  EXPECT_FALSE(e.refined);
  EXPECT_DOUBLE_EQ(e.readout_s, 0.03);
}

// A candidate that lost frames cannot win on its residual (lost frames add none); a failed run
// (non-finite score) is skipped; nothing usable is an input error.
TEST(ReadoutSearch, RunsThatLoseMoreFramesOrFailAreNotChosen) {
  std::vector<ReadoutCandidate> c = {{0.00, 3.0, 0}, {0.01, 2.0, 0}, {0.02, 0.5, 4},
                                     {0.03, std::numeric_limits<double>::quiet_NaN(), 0}};
  const ReadoutEstimate e = ChooseReadout(c);
  EXPECT_EQ(e.best_index, 1);
  EXPECT_DOUBLE_EQ(e.readout_s, 0.01);
  EXPECT_FALSE(e.refined);  // its right neighbour is not admissible
  for (auto& k : c) k.score = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ChooseReadout(c), InputError);
  EXPECT_THROW(ChooseReadout({{0.02, 1.0, 0}, {0.01, 1.0, 0}}), InputError);  // not increasing
}

// A flat residual (no motion to tell readouts apart) says so through the contrast.
TEST(ReadoutSearch, FlatResidualHasContrastOne) {
  const ReadoutEstimate e =
      ChooseReadout(Sample(ReadoutGrid(0.0, 0.03, 5), [](double) { return 1.5; }));
  EXPECT_DOUBLE_EQ(e.contrast, 1.0);
}

}  // namespace
}  // namespace rsslam::rs
