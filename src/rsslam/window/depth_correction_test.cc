// The window's points as a correction of a keyframe's semi-dense depth (depth_correction.h): a
// smooth error of the map goes, its scale stays, and samples of another surface are not used.
#include "rsslam/window/depth_correction.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rsslam::window {
namespace {

constexpr int kW = 80, kH = 60;

// The truth TrueIdepth, the map off it by e^MapLogError on 4 of 5 pixels: a shape within
// max_log_change of its median, and a scale.
double TrueIdepth(int, int y) { return 1.0 / (1.0 + 0.02 * y); }
double MapLogError(int x, int y) { return 0.3 * (x + 0.5) / kW + 0.15 * (y + 0.5) / kH + 0.5; }

DepthMap SmoothlyWrongMap() {
  DepthMap depth;
  depth.Reset(kW, kH);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const int i = depth.index(x, y);
      depth.valid[i] = (x + 3 * y) % 5 != 0;
      depth.idepth[i] = depth.idepth_smoothed[i] =
          static_cast<float>(TrueIdepth(x, y) * std::exp(MapLogError(x, y)));
      depth.idepth_var[i] = 0.01f;
    }
  }
  return depth;
}

// True samples every 4 pixels, off the pixel grid by a quarter pixel.
std::vector<DepthSample> TrueSamples() {
  std::vector<DepthSample> samples;
  for (int y = 1; y < kH; y += 4) {
    for (int x = 2; x < kW; x += 4) samples.push_back({{x + 0.25, y - 0.25}, TrueIdepth(x, y)});
  }
  return samples;
}

TEST(DepthCorrection, RemovesASmoothErrorAndKeepsTheMapsScale) {
  DepthMap depth = SmoothlyWrongMap();
  const DepthMap before = depth;
  const DepthCorrectionReport r = CorrectDepth(TrueSamples(), &depth, 4, 0.3, 100.0 / (kW * kH));
  EXPECT_TRUE(r.applied);
  EXPECT_EQ(r.samples, 20 * 15);
  EXPECT_LT(r.used, r.samples);  // those on the pixels without an estimate
  EXPECT_GT(r.used, r.samples / 2);
  // The median error, minus MapLogError at the image's centre, is the map's scale: it is left.
  EXPECT_NEAR(r.median, -0.725, 0.03);
  double worst = 0, worst_before = 0;
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const int i = depth.index(x, y);
      if (!depth.valid[i]) continue;
      EXPECT_EQ(depth.idepth_smoothed[i], depth.idepth[i]);
      const double f = depth.idepth[i] / before.idepth[i];
      EXPECT_NEAR(depth.idepth_var[i], before.idepth_var[i] * f * f, 1e-6);
      // The shape left: the log error less the map's median.
      const double e = std::log(depth.idepth[i] / TrueIdepth(x, y)) + r.median;
      const double e_before = MapLogError(x, y) + r.median;
      // Inside the outer half cells, where the field is interpolated, not extrapolated.
      if (x < 8 || y < 8 || x >= kW - 8 || y >= kH - 8) continue;
      worst = std::max(worst, std::abs(e));
      worst_before = std::max(worst_before, std::abs(e_before));
    }
  }
  EXPECT_GT(worst_before, 0.15);
  EXPECT_LT(worst, 0.02);
}

TEST(DepthCorrection, SamplesOfAnotherSurfaceOrOffTheMapAreNotUsed) {
  // One sample in four on a surface twice as near (ln 2 = 0.69 from the others' correction),
  // and two that cannot be read: the result is that of the other samples alone.
  std::vector<DepthSample> samples, true_ones;
  for (const DepthSample& s : TrueSamples()) {
    if (samples.size() % 4 == 0) {
      samples.push_back({s.pixel, 2.0 * s.idepth});
    } else {
      samples.push_back(s);
      true_ones.push_back(s);
    }
  }
  samples.push_back({{-3, 5}, 1.0});  // outside the image
  samples.push_back({{5, 5}, 0.0});   // no inverse depth
  DepthMap depth = SmoothlyWrongMap(), expected = SmoothlyWrongMap();
  const DepthCorrectionReport r = CorrectDepth(samples, &depth, 4, 0.3, 100.0 / (kW * kH));
  const DepthCorrectionReport r_true =
      CorrectDepth(true_ones, &expected, 4, 0.3, 100.0 / (kW * kH));
  EXPECT_TRUE(r_true.applied);
  EXPECT_EQ(r.samples, static_cast<int>(samples.size()));
  EXPECT_EQ(r.used, r_true.used);
  EXPECT_EQ(depth.idepth, expected.idepth);
  // With a bound beyond ln 2 they are used, and the map comes out otherwise.
  DepthMap loose = SmoothlyWrongMap();
  EXPECT_GT(CorrectDepth(samples, &loose, 4, 1.0, 100.0 / (kW * kH)).used, r.used);
  EXPECT_NE(loose.idepth, expected.idepth);
  // Fewer used samples than asked for: nothing changes.
  DepthMap few = SmoothlyWrongMap();
  const DepthCorrectionReport r_few =
      CorrectDepth(true_ones, &few, 4, 0.3, (r_true.used + 1.0) / (kW * kH));
  EXPECT_FALSE(r_few.applied);
  EXPECT_EQ(r_few.used, r_true.used);
  EXPECT_EQ(few.idepth, SmoothlyWrongMap().idepth);
}

}  // namespace
}  // namespace rsslam::window
