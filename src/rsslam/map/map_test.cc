#include <gtest/gtest.h>

#include "rsslam/map/keyframe.h"

namespace rsslam {
namespace {

PinholeCamera Camera(int w, int h) {
  PinholeCamera c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 0.8 * w;
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  return c;
}

TEST(DepthMap, ResetSizesEveryPerPixelArray) {
  DepthMap d;
  d.Reset(12, 7);
  EXPECT_EQ(d.size(), 84u);
  EXPECT_EQ(d.idepth_smoothed.size(), 84u);
  EXPECT_EQ(d.validity.size(), 84u);
  EXPECT_EQ(d.blacklist.size(), 84u);
  EXPECT_EQ(d.index(3, 2), 27);
  // 3 floats + 4 bytes per pixel.
  EXPECT_EQ(d.MemoryBytes(), 84u * 16u);
}

TEST(Frame, BuildFillsPyramidAndGradients) {
  ImageF im(64, 48);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) im(x, y) = 2.0f * x + 3.0f * y;
  const Frame f = Frame::Build(4, 1.5, im, Camera(64, 48), 3);
  EXPECT_EQ(f.id, 4);
  ASSERT_EQ(f.num_levels(), 3);
  EXPECT_EQ(f.image(2).width(), 16);
  EXPECT_FLOAT_EQ(f.gx[0](10, 10), 2.0f);
  EXPECT_FLOAT_EQ(f.gy[0](10, 10), 3.0f);
  // Level 1 pixels are 2 level-0 pixels apart.
  EXPECT_FLOAT_EQ(f.gx[1](5, 5), 4.0f);
  const size_t level0 = 64 * 48 * sizeof(float);
  EXPECT_GT(f.MemoryBytes(), 3 * level0);
  Frame g = f;
  g.ReleaseGradients();
  EXPECT_LT(g.MemoryBytes(), 2 * level0);
}

TEST(Frame, BuildWithoutGradientsKeepsOnlyThePyramid) {
  ImageF im(64, 48, 1.0f);
  const Frame f = Frame::Build(4, 1.5, im, Camera(64, 48), 3, /*gradients=*/false);
  ASSERT_EQ(f.num_levels(), 3);
  EXPECT_TRUE(f.gx.empty());
  EXPECT_TRUE(f.gy.empty());
  // Strides are multiples of 8 floats: 64, 32, 16 wide.
  EXPECT_EQ(f.MemoryBytes(), (64 * 48 + 32 * 24 + 16 * 12) * sizeof(float));
}

TEST(Frame, BuildRejectsImageOfWrongSize) {
  EXPECT_THROW(Frame::Build(0, 0.0, ImageF(10, 10), Camera(12, 10), 1), InternalError);
}

}  // namespace
}  // namespace rsslam
