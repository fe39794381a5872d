#include "rsslam/tracking/tracking_reference.h"

#include <gtest/gtest.h>

#include <cmath>

#include "rsslam/tracking/depth_pyramid.h"
#include "rsslam/testing/tracking_scene.h"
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

// The points, value for value, against the definition: the image pyramid and its full gradient
// images (Gradients), the inverse-depth pyramid (DownsampleDepth) of the map with the smoothed
// idepth where positive; on a map with points on every image border (the gradients are
// one-sided there), some with a smoothed value, some valid with a zero or infinite variance.
TEST(TrackingReferenceTest, EqualsTheDefinitionBitForBitFromImageOrPyramid) {
  // Level sizes that are not multiples of eight: the usable pixels are compacted eight at a time.
  const PinholeCamera cam = testing::TestCamera(98, 66);
  const testing::TestRoom room;
  const testing::TestRoom::View v = room.Render(cam, SE3(), 1);
  DepthMap dm = testing::SemiDenseDepth(v.image, v.depth, 4.0f);
  for (int i = 0; i < static_cast<int>(dm.size()); ++i) {
    const int x = i % dm.width, y = i / dm.width;
    if (x == 0 || y == 0 || x == dm.width - 1 || y == dm.height - 1 || i % 7 == 0) {
      dm.valid[i] = 1;
      dm.idepth[i] = 0.3f + 0.001f * (i % 101);
      dm.idepth_var[i] = i % 11 == 0 ? 0.0f : i % 13 == 0 ? 1e31f : 1e-3f * (1 + i % 5);
    }
    // Smoothed: larger here, non-positive there (falls back to idepth), missing elsewhere.
    dm.idepth_smoothed[i] = i % 3 == 0 ? dm.idepth[i] * 1.1f : i % 3 == 1 ? -1.0f : 0.0f;
  }
  for (const bool smoothed : {true, false}) {
    TrackingReference::Options o;
    o.num_levels = 4;
    o.use_smoothed_idepth = smoothed;
    DepthMap level0 = dm;
    if (smoothed) {
      for (size_t i = 0; i < dm.size(); ++i) {
        if (dm.idepth_smoothed[i] > 0.0f) level0.idepth[i] = dm.idepth_smoothed[i];
      }
    }
    const DepthPyramid depths = DepthPyramid::Build(level0, o.num_levels);
    const ImagePyramid images = ImagePyramid::Build(v.image, o.num_levels);
    const TrackingReference from_image = TrackingReference::Build(v.image, dm, cam, o);
    const TrackingReference from_pyramid = TrackingReference::Build(images, dm, cam, o);
    for (int l = 0; l < o.num_levels; ++l) {
      const DepthMap& d = depths.levels[l];
      const ImageF& img = images.levels[l];
      ImageF gx, gy;
      Gradients(img, &gx, &gy);
      const PinholeCamera c = cam.AtLevel(l);
      const float ifx = static_cast<float>(1.0 / c.fx), ify = static_cast<float>(1.0 / c.fy);
      const float cx = static_cast<float>(c.cx), cy = static_cast<float>(c.cy);
      int k = 0, on_border = 0;
      for (const TrackingReference* ref : {&from_image, &from_pyramid}) {
        const TrackingReferenceLevel& lv = ref->level(l);
        k = 0;
        on_border = 0;
        for (int y = 0; y < d.height; ++y) {
          for (int x = 0; x < d.width; ++x) {
            const int i = d.index(x, y);
            if (!UsableIdepth(d, i)) continue;
            ASSERT_LT(k, lv.num_points) << "level " << l;
            const float z = 1.0f / d.idepth[i];
            EXPECT_EQ(lv.x[k], (x - cx) * ifx * z);
            EXPECT_EQ(lv.y[k], (y - cy) * ify * z);
            EXPECT_EQ(lv.z[k], z);
            EXPECT_EQ(lv.idepth[k], d.idepth[i]);
            EXPECT_EQ(lv.idepth_var[k], d.idepth_var[i]);
            EXPECT_EQ(lv.intensity[k], img(x, y));
            EXPECT_EQ(lv.grad_x[k], gx(x, y)) << "level " << l << " at " << x << "," << y;
            EXPECT_EQ(lv.grad_y[k], gy(x, y)) << "level " << l << " at " << x << "," << y;
            on_border += x == 0 || y == 0 || x == d.width - 1 || y == d.height - 1;
            ++k;
          }
        }
        EXPECT_EQ(lv.num_points, k) << "level " << l;
        ASSERT_EQ(lv.x.size(), static_cast<size_t>(PadToLanes(k)));
        for (size_t p = k; p < lv.x.size(); ++p) {  // padding: z = 1 on the axis, no content
          EXPECT_EQ(lv.z[p], 1.0f);
          EXPECT_EQ(lv.idepth[p], 1.0f);
          EXPECT_EQ(lv.grad_x[p], 0.0f);
        }
      }
      EXPECT_GT(k, 0) << "level " << l;
      EXPECT_GT(on_border, 0) << "level " << l;
    }
  }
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
  // A pyramid with fewer levels than asked for.
  dm.Reset(64, 48);
  EXPECT_THROW(TrackingReference::Build(ImagePyramid::Build(image, 2), dm, cam,
                                        TrackingReference::Options()),
               InputError);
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
