#include "rsslam/rs/readout_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "rsslam/util/error.h"

namespace rsslam::rs {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Runs over `frames` frames whose cost is curve(t_r) + how hard the frame is (the same for
// every candidate, as real frames are) + independent noise of `sigma`, one run per seed.
std::vector<ReadoutRun> Runs(const std::vector<double>& grid, std::function<double(double)> curve,
                             double sigma, int seeds = 1, int frames = 100) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<double> difficulty(frames);
  for (int f = 0; f < frames; ++f) difficulty[f] = 0.5 * std::sin(0.3 * f) + 0.5;
  std::vector<ReadoutRun> runs;
  for (int s = 0; s < seeds; ++s) {
    for (double t : grid) {
      ReadoutRun r;
      r.readout_s = t;
      for (int f = 0; f < frames; ++f)
        r.frame_costs.push_back(curve(t) + difficulty[f] + noise(rng));
      runs.push_back(r);
    }
  }
  return runs;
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

// The second stage fills the bracket about the best candidate, within the frame interval.
TEST(ReadoutSearch, ZoomFillsTheBracketAboutTheBest) {
  const std::vector<double> grid = {0.0, 0.006, 0.012, 0.018, 0.024, 0.030};
  const std::vector<double> z = ZoomCandidates(grid, 2, 4, 1.0 / 30);
  ASSERT_EQ(z.size(), 4u);
  EXPECT_NEAR(z[0], 0.008, 1e-12);
  EXPECT_NEAR(z[1], 0.010, 1e-12);
  EXPECT_NEAR(z[2], 0.014, 1e-12);  // 0.012 is a candidate already
  EXPECT_NEAR(z[3], 0.016, 1e-12);
  // At the upper edge: a step beyond, but below the frame interval.
  const std::vector<double> edge = ZoomCandidates(grid, 5, 4, 1.0 / 30);
  ASSERT_FALSE(edge.empty());
  for (double t : edge) {
    EXPECT_GT(t, 0.024);
    EXPECT_LT(t, 1.0 / 30);
    EXPECT_NE(t, 0.030);
  }
  EXPECT_TRUE(ZoomCandidates(grid, 2, 0, 1.0 / 30).empty());
}

// Candidates are sorted by readout whatever order the runs finished in; seeds are averaged.
TEST(ReadoutSearch, ScoresAreSortedByReadoutAndAveragedOverSeeds) {
  std::vector<ReadoutRun> runs = {
      {0.02, {3.0, 5.0}, 0}, {0.01, {1.0, 1.0}, 0}, {0.02, {2.0, 2.0}, 1}, {0.01, {2.0, kNaN}, 0}};
  const std::vector<ReadoutCandidate> c = ScoreCandidates(runs);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].readout_s, 0.01);
  EXPECT_DOUBLE_EQ(c[0].score, 1.5);  // seeds 1.0 and 2.0 (the NaN frame is not scored)
  EXPECT_DOUBLE_EQ(c[0].seed_spread, 1.0);
  EXPECT_EQ(c[0].scored_frames, 3);
  EXPECT_DOUBLE_EQ(c[1].score, 3.0);  // seeds 4.0 and 2.0
  EXPECT_EQ(c[1].lost_frames, 1);
}

// A single dip: the parabola refines the best grid point, and the interval holds the truth. The
// dip is deep enough that no neighbour is within flat_relative_range of the best.
TEST(ReadoutSearch, SingleDipIsRefinedAndItsIntervalHoldsTheMinimum) {
  const auto grid = ReadoutGrid(0.0, 0.033, 7);  // spacing 5.5 ms
  const auto dip = [](double t) { return 4000.0 * (t - 0.0187) * (t - 0.0187); };
  const ReadoutEstimate q = ChooseReadout(Runs(grid, dip, 0.002));
  EXPECT_EQ(q.shape, CurveShape::kSingleDip);
  EXPECT_TRUE(q.refined);
  EXPECT_FALSE(q.at_grid_edge);
  EXPECT_NEAR(q.readout_s, 0.0187, 3e-4);
  EXPECT_LE(q.interval_low_s, 0.0187);
  EXPECT_GE(q.interval_high_s, 0.0187);
  EXPECT_LT(q.interval_high_s - q.interval_low_s, 0.004);
  EXPECT_LE(q.interval_low_s, std::min(q.vee_s, q.readout_s));
  EXPECT_GE(q.interval_high_s, std::max(q.vee_s, q.readout_s));
  EXPECT_GT(q.noise, 0.0);
  EXPECT_GT(q.spread, 0.1);
  // More noise widens the interval.
  const ReadoutEstimate noisy = ChooseReadout(Runs(grid, dip, 0.3));
  EXPECT_GT(noisy.interval_high_s - noisy.interval_low_s, q.interval_high_s - q.interval_low_s);
}

// fr3_teddy's curve (issue 27): 2.54 / 2.82 / 2.47 / 2.73 at 10 / 20 / 30 / 40 ms is two dips,
// reported as such: no parabola across them, and an interval that holds both.
TEST(ReadoutSearch, TwoDipsAreReportedAndNotRefined) {
  const std::vector<double> grid = {0.01, 0.02, 0.03, 0.04};
  const std::vector<double> level = {2.54, 2.82, 2.47, 2.73};
  const ReadoutEstimate e = ChooseReadout(Runs(
      grid, [&](double t) { return level[static_cast<int>(std::lround(t * 100)) - 1]; }, 0.05));
  EXPECT_EQ(e.shape, CurveShape::kSeveralDips);
  EXPECT_EQ(e.dips, (std::vector<int>{0, 2}));
  EXPECT_FALSE(e.refined);
  EXPECT_EQ(e.best_index, 2);
  EXPECT_DOUBLE_EQ(e.readout_s, 0.03);
  EXPECT_LE(e.interval_low_s, 0.025);  // at least the grid's resolution about the best
  EXPECT_GE(e.interval_high_s, 0.035);
  // With the dips closer than the noise, the resamples choose either: the interval holds both.
  const std::vector<double> close = {2.50, 2.82, 2.47, 2.73};
  const ReadoutEstimate c = ChooseReadout(Runs(
      grid, [&](double t) { return close[static_cast<int>(std::lround(t * 100)) - 1]; }, 0.3));
  EXPECT_LE(c.interval_low_s, 0.01);
  EXPECT_GE(c.interval_high_s, 0.03);
  EXPECT_LE(c.tied_low_s, 0.01);
}

// A V-shaped dip: the symmetric V finds its bottom exactly, the parabola not; the interval
// holds both.
TEST(ReadoutSearch, AVeeShapedDipIsBracketedByBothModels) {
  const std::vector<double> x = {0.0, 0.01, 0.02, 0.03};
  std::vector<double> s;
  for (double t : x) s.push_back(1.0 + 50.0 * std::abs(t - 0.013));
  const ReadoutEstimate e = AnalyseCurve(x, s, std::vector<bool>(4, true), 0.001);
  ASSERT_TRUE(e.refined);
  EXPECT_NEAR(e.vee_s, 0.013, 1e-12);
  EXPECT_GT(std::abs(e.readout_s - 0.013), 5e-4);
  const ReadoutEstimate b = ChooseReadout(Runs(
      x, [](double t) { return 50.0 * std::abs(t - 0.013); }, 0.001));
  EXPECT_LE(b.interval_low_s, 0.013);
  EXPECT_GE(b.interval_high_s, 0.013);
}

// A flat-bottomed dip: the interval holds every readout the curve cannot tell from the best.
TEST(ReadoutSearch, AFlatBottomIsInTheInterval) {
  const auto grid = ReadoutGrid(0.0, 0.03, 11);  // 3 ms apart
  const ReadoutEstimate e = ChooseReadout(Runs(
      grid, [](double t) { return t < 0.004 || t > 0.013 ? 2.0 : (t < 0.008 ? 1.0 : 1.01); },
      0.001));
  EXPECT_EQ(e.shape, CurveShape::kSingleDip);
  EXPECT_DOUBLE_EQ(e.tied_low_s, 0.006);
  EXPECT_DOUBLE_EQ(e.tied_high_s, 0.012);
  EXPECT_LE(e.interval_low_s, 0.006);
  EXPECT_GE(e.interval_high_s, 0.012);
}

// A bump smaller than the noise is no second dip.
TEST(ReadoutSearch, ABumpWithinTheNoiseIsNoDip) {
  const std::vector<double> x = {0.0, 0.01, 0.02, 0.03, 0.04};
  const std::vector<double> s = {3.0, 2.00, 2.05, 1.0, 2.5};
  const std::vector<bool> ok(5, true);
  EXPECT_EQ(AnalyseCurve(x, s, ok, 0.1).shape, CurveShape::kSingleDip);
  const ReadoutEstimate sharp = AnalyseCurve(x, s, ok, 0.001);
  EXPECT_EQ(sharp.shape, CurveShape::kSeveralDips);
  EXPECT_EQ(sharp.dips, (std::vector<int>{1, 3}));
}

// A flat curve (no motion during readout) says so, with every readout tied to the best.
TEST(ReadoutSearch, FlatCurveCannotTellReadoutsApart) {
  const auto grid = ReadoutGrid(0.0, 0.03, 5);
  const ReadoutEstimate e = ChooseReadout(Runs(
      grid, [](double t) { return 1.5 + 0.1 * t; }, 0.01));
  EXPECT_EQ(e.shape, CurveShape::kFlat);
  EXPECT_FALSE(e.refined);
  EXPECT_DOUBLE_EQ(e.tied_low_s, 0.0);
  EXPECT_DOUBLE_EQ(e.tied_high_s, 0.03);
  EXPECT_GT(e.contrast, 0.97);
}

TEST(ReadoutSearch, MinimumAtTheEdgeIsFlaggedAndNotExtrapolated) {
  const ReadoutEstimate e = ChooseReadout(Runs(
      ReadoutGrid(0.0, 0.03, 4), [](double t) { return 2.0 - 30 * t; }, 0.01));
  EXPECT_TRUE(e.at_grid_edge);
  EXPECT_FALSE(e.refined);
  EXPECT_DOUBLE_EQ(e.readout_s, 0.03);
}

// A candidate that lost frames cannot win on its cost (lost frames add none); a failed run
// (no scored frame) is skipped; nothing usable is an input error. One frame lost by one of
// three seeds over 100 frames is within the tolerance.
TEST(ReadoutSearch, RunsThatLoseMoreFramesOrFailAreNotChosen) {
  std::vector<ReadoutRun> runs = {
      {0.00, {3.0, 3.0}, 0}, {0.01, {2.0, 2.0}, 0}, {0.02, {0.5, 0.5}, 4}, {0.03, {kNaN, kNaN}, 0}};
  const ReadoutEstimate e = ChooseReadout(runs);
  EXPECT_EQ(e.best_index, 1);
  EXPECT_DOUBLE_EQ(e.readout_s, 0.01);
  EXPECT_FALSE(e.refined);  // its right neighbour is not admissible
  for (auto& r : runs) r.frame_costs = {kNaN, kNaN};
  EXPECT_THROW(ChooseReadout(runs), InputError);
  EXPECT_THROW(ChooseReadout({{0.01, {1.0}, 0}, {0.02, {1.0, 2.0}, 0}}), InputError);

  std::vector<ReadoutRun> seeds = Runs(
      {0.0, 0.01, 0.02}, [](double t) { return t == 0.01 ? 0.5 : 1.0; }, 0.01, 3);
  seeds[1].lost_frames = 1;  // seed 0 of 10 ms
  EXPECT_EQ(ChooseReadout(seeds).best_index, 1);
  seeds[4].lost_frames = 20;  // seed 1 of 10 ms: 7 lost per run on average
  EXPECT_NE(ChooseReadout(seeds).best_index, 1);
}

}  // namespace
}  // namespace rsslam::rs
