#include "rsslam/tracking/tracking_reference.h"

#include <gtest/gtest.h>

#include <cmath>

#include "rsslam/tracking/depth_pyramid.h"
#include "rsslam/tracking/test_scene.h"
#include "rsslam/tracking/tracking_frame.h"
#include "rsslam/util/error.h"

namespace rsslam {
namespace {

DepthMap SmallMap() {
  DepthMap d;
  d.Reset(4, 2);
  // Block (0, 0): two valid pixels with variances 1 and 3; block (1, 0): none valid.
  d.idepth[d.index(0, 0)] = 1.0f;
  d.idepth_var[d.index(0, 0)] = 1.0f;
  d.valid[d.index(0, 0)] = 1;
  d.idepth[d.index(1, 1)] = 2.0f;
  d.idepth_var[d.index(1, 1)] = 3.0f;
  d.valid[d.index(1, 1)] = 1;
  d.idepth[d.index(2, 0)] = 5.0f;  // flagged invalid: ignored
  d.idepth_var[d.index(2, 0)] = 1.0f;
  return d;
}

TEST(DepthPyramidTest, InverseVarianceWeightedAverageOfValidPixels) {
  const DepthMap half = DownsampleDepth(SmallMap());
  ASSERT_EQ(half.width, 2);
  ASSERT_EQ(half.height, 1);
  EXPECT_EQ(half.valid[0], 1);
  EXPECT_NEAR(half.idepth[0], (1.0 / 1 + 2.0 / 3) / (1.0 + 1.0 / 3), 1e-6);
  EXPECT_NEAR(half.idepth_var[0], 1.0 / (1.0 + 1.0 / 3), 1e-6);
  EXPECT_EQ(half.valid[1], 0);
}

TEST(TrackingReferenceTest, PointsAreTheUnprojectedValidPixelsOfEachLevel) {
  const PinholeCamera cam = testing::TestCamera(160, 120);
  const testing::TestRoom room;
  const testing::TestRoom::View v = room.Render(cam, SE3(), 1);
  const DepthMap dm = testing::SemiDenseDepth(v.image, v.depth, 6.0f);
  const TrackingReference ref = TrackingReference::Build(v.image, dm, cam);
  ASSERT_EQ(ref.num_levels(), 5);
  const DepthPyramid depths = DepthPyramid::Build(dm, 5);
  size_t expected_bytes = 0;
  for (int l = 0; l < 5; ++l) {
    const TrackingReferenceLevel& lv = ref.level(l);
    int valid = 0;
    for (int i = 0; i < depths.levels[l].width * depths.levels[l].height; ++i) {
      valid += UsableIdepth(depths.levels[l], i) ? 1 : 0;
    }
    EXPECT_EQ(lv.num_points, valid) << "level " << l;
    EXPECT_GT(lv.num_points, 0);
    EXPECT_EQ(lv.x.size() % kTrackingLanes, 0u);
    // Every point projects back to a pixel centre of its level with its inverse depth.
    for (int i = 0; i < lv.num_points; ++i) {
      const Eigen::Vector2d px = lv.camera.Project(Vec3(lv.x[i], lv.y[i], lv.z[i]));
      ASSERT_NEAR(px.x(), std::round(px.x()), 1e-3);
      ASSERT_NEAR(px.y(), std::round(px.y()), 1e-3);
      const int j = depths.levels[l].index(int(std::lround(px.x())), int(std::lround(px.y())));
      ASSERT_TRUE(UsableIdepth(depths.levels[l], j));
      ASSERT_FLOAT_EQ(lv.idepth[i], depths.levels[l].idepth[j]);
      ASSERT_NEAR(lv.z[i] * lv.idepth[i], 1.0f, 1e-6f);
    }
    expected_bytes += 8 * lv.x.capacity() * sizeof(float);
  }
  EXPECT_GE(ref.MemoryBytes(), expected_bytes);
  EXPECT_LT(ref.MemoryBytes(), expected_bytes + 4096);
}

TEST(TrackingReferenceTest, PrefersSmoothedIdepth) {
  const PinholeCamera cam = testing::TestCamera(64, 48);
  const ImageF image(64, 48, 100.0f);
  DepthMap dm;
  dm.Reset(64, 48);
  dm.idepth[dm.index(10, 10)] = 0.5f;
  dm.idepth_smoothed[dm.index(10, 10)] = 0.25f;
  dm.idepth_var[dm.index(10, 10)] = 0.01f;
  dm.valid[dm.index(10, 10)] = 1;
  TrackingReference::Options o;
  o.num_levels = 2;
  EXPECT_FLOAT_EQ(TrackingReference::Build(image, dm, cam, o).level(0).idepth[0], 0.25f);
  o.use_smoothed_idepth = false;
  EXPECT_FLOAT_EQ(TrackingReference::Build(image, dm, cam, o).level(0).idepth[0], 0.5f);
}

TEST(TrackingReferenceTest, RejectsMismatchedInput) {
  const PinholeCamera cam = testing::TestCamera(64, 48);
  const ImageF image(64, 48);
  DepthMap dm;
  dm.Reset(32, 48);
  EXPECT_THROW(TrackingReference::Build(image, dm, cam), InputError);
  dm.Reset(64, 48);
  PinholeCamera bad = cam;
  bad.fx = -1;
  EXPECT_THROW(TrackingReference::Build(image, dm, bad), InputError);
  TrackingReference::Options o;
  o.num_levels = 6;  // 64 >> 5 = 2 pixels: too small
  EXPECT_THROW(TrackingReference::Build(image, dm, cam, o), InputError);
  EXPECT_THROW(TrackingFrame::Build(ImageF(10, 10), cam, 5), InputError);
}

TEST(TrackingFrameTest, FromMapFrameEqualsFromImage) {
  const PinholeCamera cam = testing::TestCamera(80, 60);
  const testing::TestRoom room;
  const ImageF img = room.Render(cam, SE3(), 1).image;
  const TrackingFrame a = TrackingFrame::Build(img, cam, 4);
  const TrackingFrame b = TrackingFrame::Build(Frame::Build(0, 0.0, img, cam, 4));
  ASSERT_EQ(b.num_levels(), 4);
  for (int l = 0; l < 4; ++l) {
    ASSERT_EQ(a.level(l).igg.size(), b.level(l).igg.size());
    for (size_t i = 0; i < a.level(l).igg.size(); ++i) {
      ASSERT_NEAR(a.level(l).igg[i], b.level(l).igg[i], 1e-4f) << "level " << l << " " << i;
    }
  }
}

}  // namespace
}  // namespace rsslam
