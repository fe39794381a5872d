#include "rsslam/rs/invalid_region.h"

#include <gtest/gtest.h>

#include <cmath>

#include "rsslam/rs/rectifier.h"

namespace rsslam::rs {
namespace {

// A textured image: gradients are nonzero almost everywhere.
ImageF Texture(int w, int h) {
  ImageF im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      im(x, y) = static_cast<float>(128 + 60 * std::sin(0.7 * x) + 50 * std::cos(0.45 * y));
  return im;
}

TEST(InvalidRegion, MaskPyramidGrowsByTheMarginAtEveryLevel) {
  const int w = 64, h = 32;
  std::vector<uint8_t> valid(static_cast<size_t>(w) * h, 1);
  valid[static_cast<size_t>(10) * w + 20] = 0;  // one invalid pixel at (20, 10)
  const auto m = InvalidMaskPyramid(valid, w, h, 3, 2);
  ASSERT_EQ(m.size(), 3u);
  // Level 0: exactly the 5 × 5 square around it.
  int count0 = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool in = std::abs(x - 20) <= 2 && std::abs(y - 10) <= 2;
      EXPECT_EQ(m[0][static_cast<size_t>(y) * w + x] != 0, in) << x << "," << y;
      count0 += m[0][static_cast<size_t>(y) * w + x];
    }
  EXPECT_EQ(count0, 25);
  // Level 2: the pixel lies in the level-2 pixel (5, 2); ±2 around it.
  const int w2 = w / 4, h2 = h / 4;
  for (int y = 0; y < h2; ++y)
    for (int x = 0; x < w2; ++x) {
      const bool in = std::abs(x - 5) <= 2 && std::abs(y - 2) <= 2;
      EXPECT_EQ(m[2][static_cast<size_t>(y) * w2 + x] != 0, in) << x << "," << y;
    }
  // Nothing invalid: nothing returned.
  std::vector<uint8_t> all(static_cast<size_t>(w) * h, 1);
  EXPECT_TRUE(InvalidMaskPyramid(all, w, h, 3, 2).empty());
}

TEST(InvalidRegion, RectifiedBorderFillGetsNoGradientAndNoDepth) {
  // A fast pan during the readout: the rectified image has a wide invalid band on one side.
  PinholeCamera cam = PinholeCamera::Centred(160, 120, 125);
  RollingShutterTiming timing;
  timing.readout_s = 0.03;
  const Vec6 xi = (Vec6() << 0, 0, 0, 0, 3.0, 0).finished();  // 3 rad/s about y
  const IntraFrameMotion motion(0.0, SE3(), 0.03, SE3::Exp(0.03 * xi));
  RectifierOptions ro;
  ro.model = RectifyModel::kRotation;
  const RowWarp warp(cam, timing, motion, 0.0, ro);
  const ImageF raw = Texture(cam.width, cam.height);
  ImageF rect;
  std::vector<uint8_t> valid;
  RectifyImage(raw, warp, &rect, &valid);
  int invalid = 0;
  for (uint8_t v : valid) invalid += v ? 0 : 1;
  ASSERT_GT(invalid, cam.width * cam.height / 20);  // the band exists

  Frame frame = Frame::Build(0, 0.0, rect, cam, 3);
  // Without suppression the fill is textured (stretched border rows): candidates for depth.
  int textured_fill = 0;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      if (!valid[static_cast<size_t>(y) * cam.width + x] && std::abs(frame.gy[0](x, y)) > 1.0f)
        ++textured_fill;
  ASSERT_GT(textured_fill, invalid / 4);

  const int margin = 2;
  SuppressInvalidPixels(valid, margin, &frame);
  const auto masks = InvalidMaskPyramid(valid, cam.width, cam.height, 3, margin);
  for (int l = 0; l < 3; ++l) {
    const int wl = frame.gx[l].width();
    int kept = 0, zeroed = 0;
    for (int y = 0; y < frame.gx[l].height(); ++y)
      for (int x = 0; x < wl; ++x) {
        const bool bad = masks[l][static_cast<size_t>(y) * wl + x];
        const bool zero = frame.gx[l](x, y) == 0.0f && frame.gy[l](x, y) == 0.0f;
        if (bad) {
          EXPECT_TRUE(zero) << "level " << l << " " << x << "," << y;
          ++zeroed;
        } else if (!zero) {
          ++kept;
        }
      }
    EXPECT_GT(zeroed, 0) << l;
    EXPECT_GT(kept, 0) << l;  // the valid part keeps its texture
  }

  // Tracking's copy: non-finite intensity exactly on the fill (each level's footprint), finite
  // elsewhere, finite gradients everywhere.
  const Frame tracked = FrameForTracking(frame, valid);
  const auto exact = InvalidMaskPyramid(valid, cam.width, cam.height, 3, 0);
  for (int l = 0; l < 3; ++l) {
    const ImageF& im = tracked.image(l);
    int nonfinite = 0;
    for (int y = 0; y < im.height(); ++y)
      for (int x = 0; x < im.width(); ++x) {
        const bool bad = exact[l][static_cast<size_t>(y) * im.width() + x];
        EXPECT_EQ(!std::isfinite(im(x, y)), bad) << "level " << l << " " << x << "," << y;
        EXPECT_TRUE(std::isfinite(tracked.gx[l](x, y)) && std::isfinite(tracked.gy[l](x, y)));
        nonfinite += bad ? 1 : 0;
      }
    EXPECT_GT(nonfinite, 0) << l;
    EXPECT_TRUE(std::isfinite(frame.image(l)(0, 0)));  // the mapping frame stays finite
  }

  DepthMap dm;
  dm.Reset(cam.width, cam.height);
  std::fill(dm.valid.begin(), dm.valid.end(), 1);
  const int dropped = DropInvalidDepth(valid, margin, &dm);
  int left = 0;
  for (size_t i = 0; i < dm.valid.size(); ++i) {
    if (valid[i] == 0) {
      EXPECT_EQ(dm.valid[i], 0);
    }
    left += dm.valid[i];
  }
  EXPECT_GE(dropped, invalid);
  EXPECT_EQ(left + dropped, cam.width * cam.height);
  EXPECT_GT(left, cam.width * cam.height / 2);
}

}  // namespace
}  // namespace rsslam::rs
