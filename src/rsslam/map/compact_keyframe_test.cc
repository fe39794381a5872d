#include "rsslam/map/compact_keyframe.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <stdexcept>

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

// A semi-dense keyframe: about a fifth of the pixels carry an estimate, a few more only a
// blacklist or stereo-skip count, the rest nothing.
Keyframe SemiDenseKeyframe(int w, int h, bool whole_grey_levels) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  ImageF im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float g = static_cast<float>((x * 7 + y * 13) % 256);
      im(x, y) = whole_grey_levels ? g : g + 0.37f * u(rng);
    }
  Keyframe kf;
  kf.frame = Frame::Build(3, 0.5, im, Camera(w, h), 3);
  kf.depth.Reset(w, h);
  for (size_t i = 0; i < kf.depth.size(); ++i) {
    const float r = u(rng);
    if (r < 0.2f) {
      kf.depth.valid[i] = 1;
      kf.depth.idepth[i] = 0.2f + 2.0f * u(rng);
      kf.depth.idepth_var[i] = 1e-4f * (1.0f + u(rng));
      kf.depth.idepth_smoothed[i] = kf.depth.idepth[i] * 0.99f;
      kf.depth.validity[i] = static_cast<uint8_t>(5 + 20 * u(rng));
    } else if (r < 0.25f) {
      kf.depth.blacklist[i] = -2;
      kf.depth.stereo_skip[i] = 3;
    } else if (r < 0.26f) {
      kf.depth.idepth[i] = -0.0f;  // an invalidated estimate leaves its value behind
    }
  }
  return kf;
}

bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

void ExpectSameKeyframe(const Keyframe& a, const Keyframe& b) {
  EXPECT_TRUE(SameBits(a.depth.idepth, b.depth.idepth));
  EXPECT_TRUE(SameBits(a.depth.idepth_var, b.depth.idepth_var));
  EXPECT_TRUE(SameBits(a.depth.idepth_smoothed, b.depth.idepth_smoothed));
  EXPECT_EQ(a.depth.valid, b.depth.valid);
  EXPECT_EQ(a.depth.validity, b.depth.validity);
  EXPECT_EQ(a.depth.blacklist, b.depth.blacklist);
  EXPECT_EQ(a.depth.stereo_skip, b.depth.stereo_skip);
  ASSERT_EQ(a.frame.num_levels(), b.frame.num_levels());
  for (int l = 0; l < a.frame.num_levels(); ++l) {
    const ImageF& ia = a.frame.image(l);
    const ImageF& ib = b.frame.image(l);
    ASSERT_EQ(ia.width(), ib.width());
    for (int y = 0; y < ia.height(); ++y)
      ASSERT_EQ(std::memcmp(ia.row(y), ib.row(y), ia.width() * sizeof(float)), 0) << l << " " << y;
  }
}

TEST(CompactKeyframe, RestoresImagePyramidAndEveryDepthFieldBitForBit) {
  for (const bool whole : {true, false}) {
    const Keyframe kf = SemiDenseKeyframe(96, 64, whole);
    const CompactKeyframe c = CompactKeyframe::From(kf);
    EXPECT_EQ(c.image_8bit, whole);
    Keyframe restored;
    c.RestoreInto(&restored);
    ExpectSameKeyframe(kf, restored);
    EXPECT_TRUE(restored.frame.gx.empty());
  }
}

TEST(CompactKeyframe, SerializedAndParsedItRestoresTheSameKeyframe) {
  for (const bool whole : {true, false}) {
    const Keyframe kf = SemiDenseKeyframe(96, 64, whole);
    const std::vector<uint8_t> bytes = CompactKeyframe::From(kf).Serialize();
    const CompactKeyframe parsed = CompactKeyframe::Parse(bytes);
    EXPECT_EQ(parsed.image_8bit, whole);
    Keyframe restored;
    parsed.RestoreInto(&restored);
    ExpectSameKeyframe(kf, restored);
  }
}

TEST(CompactKeyframe, ParseRefusesBytesThatAreNotAWholeKeyframe) {
  const std::vector<uint8_t> bytes =
      CompactKeyframe::From(SemiDenseKeyframe(32, 24, true)).Serialize();
  std::vector<uint8_t> cut(bytes.begin(), bytes.end() - 1), longer = bytes, foreign = bytes;
  longer.push_back(0);
  foreign[0] ^= 1;
  for (const auto* b : {&cut, &longer, &foreign}) {
    EXPECT_THROW(CompactKeyframe::Parse(*b), std::runtime_error);
  }
  EXPECT_NO_THROW(CompactKeyframe::Parse(bytes));
}

TEST(CompactKeyframe, SemiDenseKeyframeTakesAFractionOfItsFullSize) {
  const Keyframe kf = SemiDenseKeyframe(96, 64, true);
  const CompactKeyframe c = CompactKeyframe::From(kf);
  // About 26 % of the pixels keep 16 bytes, every pixel a grey byte and a state bit.
  const double pixels = 96.0 * 64.0;
  EXPECT_NEAR(static_cast<double>(c.num_states()) / pixels, 0.26, 0.03);
  EXPECT_LT(c.MemoryBytes(), 0.3 * 16 * pixels + 1.2 * pixels);
  EXPECT_LT(5 * c.MemoryBytes(), kf.MemoryBytes());
}

// Every step, on widths whose rows do and do not start on a 64-pixel word of the state bits.
TEST(CompactKeyframe, VisitEstimatesGivesTheValidPixelsOnTheStepGrid) {
  for (const int width : {96, 100, 128}) {
    const Keyframe kf = SemiDenseKeyframe(width, 64, true);
    const CompactKeyframe c = CompactKeyframe::From(kf);
    for (const int step : {1, 2, 3, 4}) {
      std::vector<int> expected, visited;  // pixel indices, in row-major order
      for (int y = 0; y < 64; y += step) {
        for (int x = 0; x < width; x += step) {
          if (kf.depth.valid[kf.depth.index(x, y)]) expected.push_back(kf.depth.index(x, y));
        }
      }
      c.VisitEstimates(step, [&](int x, int y, float idepth, float var, int validity, float grey) {
        const int i = kf.depth.index(x, y);
        visited.push_back(i);
        ASSERT_TRUE(kf.depth.valid[i]);
        EXPECT_EQ(idepth, kf.depth.idepth[i]);
        EXPECT_EQ(var, kf.depth.idepth_var[i]);
        EXPECT_EQ(validity, kf.depth.validity[i]);
        EXPECT_EQ(grey, kf.frame.image(0)(x, y));
      });
      EXPECT_EQ(visited, expected) << width << " step " << step;
      EXPECT_GT(expected.size(), 50u) << width << " step " << step;
    }
  }
}

}  // namespace
}  // namespace rsslam
