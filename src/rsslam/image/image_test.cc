#include "rsslam/image/image.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <utility>
#include <vector>

#include "rsslam/image/image_io.h"
#include "rsslam/image/sample.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

ImageF Ramp(int w, int h, float ax, float ay) {
  ImageF img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img(x, y) = ax * x + ay * y + 3.0f;
  return img;
}

TEST(ImageF, RowsAreAlignedToEightFloats) {
  ImageF img(13, 5);
  EXPECT_EQ(img.stride() % 8, 0);
  EXPECT_GE(img.stride(), 13);
  EXPECT_EQ(img.row(1) - img.row(0), img.stride());
}

TEST(ImageF, BilinearIsExactOnLinearImages) {
  const ImageF img = Ramp(20, 10, 2.0f, -0.5f);
  EXPECT_NEAR(img.Bilinear(3.25f, 4.75f), 2.0f * 3.25f - 0.5f * 4.75f + 3.0f, 1e-5);
  EXPECT_NEAR(img.Bilinear(19.0f, 9.0f), 2.0f * 19 - 0.5f * 9 + 3.0f, 1e-5);  // last pixel
}

TEST(ImageF, GradientsOfRampAreItsSlopes) {
  const ImageF img = Ramp(16, 12, 1.5f, -2.0f);
  ImageF gx, gy;
  Gradients(img, &gx, &gy);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 16; ++x) {
      EXPECT_NEAR(gx(x, y), 1.5f, 1e-5);
      EXPECT_NEAR(gy(x, y), -2.0f, 1e-5);
    }
}

TEST(ImagePyramid, AveragesTwoByTwoBlocksAndHalvesSizes) {
  const ImageF img = Ramp(17, 11, 1.0f, 10.0f);
  const auto p = ImagePyramid::Build(img, 3);
  ASSERT_EQ(p.levels.size(), 3u);
  EXPECT_EQ(p.levels[1].width(), 8);
  EXPECT_EQ(p.levels[1].height(), 5);
  EXPECT_EQ(p.levels[2].width(), 4);
  // Mean of the block at (2x..2x+1, 2y..2y+1) of a linear image is its value at (2x+.5, 2y+.5).
  EXPECT_NEAR(p.levels[1](3, 2), 1.0f * 6.5f + 10.0f * 4.5f + 3.0f, 1e-4);
}

TEST(ImageIo, RoundTripsEightBitAndRejectsMissingAndCorruptFiles) {
  const auto dir = rsslam::testing::ScratchDir("image_io");
  ImageF img(31, 7);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 31; ++x) img(x, y) = static_cast<float>((x * 7 + y * 13) % 256);
  const std::string path = (dir / "a.png").string();
  SaveImagePng8(img, path);
  const auto back = LoadImageGrey(path);
  ASSERT_TRUE(back.grey.SameSize(img));
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 31; ++x) EXPECT_EQ(back.grey(x, y), img(x, y));

  EXPECT_THROW(LoadImageGrey((dir / "missing.png").string()), InputError);
  const std::string corrupt = (dir / "corrupt.png").string();
  {
    std::FILE* f = std::fopen(corrupt.c_str(), "wb");
    std::fputs("\x89PNG\r\n", f);
    std::fclose(f);
  }
  try {
    LoadImageGrey(corrupt);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), corrupt);
  }
}

TEST(ImageIo, SixteenBitPngStoresScaledValues) {
  const auto dir = rsslam::testing::ScratchDir("image_io16");
  ImageF depth(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) depth(x, y) = 0.37f * x + 1.1f * y;  // metres
  depth(4, 2) = 20.0f;                                               // beyond 65535 / 5000: clamped
  const std::string path = (dir / "d.png").string();
  SaveImagePng16(depth, 5000.0, path);
  const auto back = LoadImageGrey(path);  // 16-bit values come back scaled by 255 / 65535
  ASSERT_EQ(back.bit_depth, 16);
  for (int y = 0; y < 3; ++y) {
    for (int x = 0; x < 5; ++x) {
      const double stored = back.grey(x, y) * 65535.0 / 255.0;
      const double expected = std::min(65535.0, std::round(depth(x, y) * 5000.0));
      EXPECT_NEAR(stored, expected, 0.01) << x << "," << y;
    }
  }
}

// The many-point loop against ImageF::Bilinear of the clamped point, on both of its loops and a
// count of points that leaves a tail: bit for bit, points on and beyond every border included.
TEST(SampleBilinearClamped, IsBilinearOfTheClampedPointBitForBit) {
  const int w = 37, h = 23;
  ImageF image(w, h);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> value(-50.0f, 300.0f), ux(-3.0f, w + 2.0f),
      uy(-3.0f, h + 2.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) image(x, y) = value(rng);
  std::vector<float> xs = {0.0f, w - 1.0f, w - 1.0f, -0.0f,
                           5.0f, w - 1.5f, -1e-7f,   w - 1.0f + 1e-5f};
  std::vector<float> ys = {0.0f, h - 1.0f, 4.5f, 3.25f, h - 1.0f, -2.0f, h + 7.0f, 0.5f};
  while (xs.size() < 1003) {
    xs.push_back(ux(rng));
    ys.push_back(uy(rng));
  }
  const int n = static_cast<int>(xs.size());
  for (const bool allow_avx2 : {false, true}) {
    std::vector<float> out(n);
    std::vector<uint8_t> inside(n, 7);
    SampleBilinearClamped(image, xs.data(), ys.data(), n, out.data(), inside.data(), allow_avx2);
    int outside = 0;
    for (int k = 0; k < n; ++k) {
      const float cx = std::clamp(xs[k], 0.0f, w - 1.0f), cy = std::clamp(ys[k], 0.0f, h - 1.0f);
      const float expected = image.Bilinear(cx, cy);
      ASSERT_EQ(std::memcmp(&out[k], &expected, sizeof expected), 0)
          << "point " << k << " (" << xs[k] << ", " << ys[k] << "): " << out[k] << " vs "
          << expected << (allow_avx2 ? " (avx2)" : " (baseline)");
      ASSERT_EQ(inside[k], cx == xs[k] && cy == ys[k] ? 1 : 0) << "point " << k;
      outside += inside[k] == 0;
    }
    EXPECT_GT(outside, 100);  // the border cases were exercised
  }
}

}  // namespace
}  // namespace rsslam

// Catmull–Rom reproduces the samples and any quadratic exactly (away from the repeated border),
// so the rectifier's bicubic resampling does not blur smooth content.
TEST(ImageBicubic, ReproducesSamplesAndQuadratics) {
  rsslam::ImageF img(12, 10);
  const auto f = [](double x, double y) {
    return 3.0 + 0.5 * x - 0.25 * y + 0.1 * x * x + 0.05 * x * y - 0.2 * y * y;
  };
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) img(x, y) = static_cast<float>(f(x, y));
  EXPECT_NEAR(img.Bicubic(4.0f, 5.0f), img(4, 5), 1e-5);
  for (const auto& [x, y] : {std::pair{2.25f, 3.5f}, {5.5f, 5.5f}, {7.9f, 1.1f}, {1.0f, 7.75f}}) {
    EXPECT_NEAR(img.Bicubic(x, y), f(x, y), 1e-4) << x << " " << y;
    // Bilinear interpolation is off by the curvature there.
  }
  EXPECT_GT(std::abs(img.Bilinear(5.5f, 5.5f) - f(5.5, 5.5)), 1e-2);
  // Border positions stay finite and within the image's range.
  EXPECT_TRUE(std::isfinite(img.Bicubic(0.0f, 0.0f)));
  EXPECT_NEAR(img.Bicubic(11.0f, 9.0f), img(11, 9), 1e-4);
}
