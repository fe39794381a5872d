// InRawRows (raw_rows.h): each candidate moved to where the raw image's row camera sees its
// point, so that read back through the row cameras (R2) it lies on the surface the rectified
// depth describes; without motion nothing moves.
#include "rsslam/window/raw_rows.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rsslam::window {
namespace {

const PinholeCamera kCamera = PinholeCamera::Centred(320, 240, 250);

// A smooth surface in the first-row camera: inverse depth as a function of the rectified pixel.
double SurfaceIdepth(double x, double y) { return 0.5 + 0.15 * std::sin(x / 25.0) + 0.001 * y; }

// A candidate at every 4th pixel of the rectified image inside the margin, on the surface, each
// in a cell of its own.
std::vector<Candidate> RectifiedCandidates() {
  std::vector<Candidate> out;
  for (int y = kCandidateMargin; y < kCamera.height - kCandidateMargin; y += 4) {
    for (int x = kCandidateMargin; x < kCamera.width - kCandidateMargin; x += 4) {
      const int cell = static_cast<int>(out.size());
      out.push_back({x, y, static_cast<float>(SurfaceIdepth(x, y)), 1e-4f, cell});
    }
  }
  return out;
}

// A raw image of grey level 100 + slope · x² / 100: the gradient grows to the right.
ImageF RawImage(double slope) {
  ImageF image(kCamera.width, kCamera.height);
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      image(x, y) = static_cast<float>(100 + slope * x * x / 100);
    }
  }
  return image;
}

KeyframeRowMotion Motion(const Vec6& velocity) {
  KeyframeRowMotion m;
  m.velocity = velocity;
  m.timing.readout_s = 0.03;
  return m;
}

TEST(InRawRows, WithoutMotionTheCandidatesStayWhereTheyAre) {
  const std::vector<Candidate> rectified = RectifiedCandidates();
  const std::vector<Candidate> raw =
      InRawRows(rectified, KeyframeRows(Motion(Vec6::Zero()), kCamera, kCamera), RawImage(0));
  ASSERT_EQ(raw.size(), rectified.size());
  for (size_t i = 0; i < raw.size(); ++i) {
    ASSERT_EQ(raw[i].x, rectified[i].x) << i;
    ASSERT_EQ(raw[i].y, rectified[i].y) << i;
    ASSERT_EQ(raw[i].cell, rectified[i].cell) << i;
    ASSERT_FLOAT_EQ(raw[i].idepth, rectified[i].idepth) << i;
    ASSERT_FLOAT_EQ(raw[i].idepth_var, rectified[i].idepth_var) << i;
  }
}

TEST(InRawRows, ReadBackThroughTheRowCamerasTheyLieOnTheSurface) {
  Vec6 velocity;
  velocity << 0.3, -0.1, 0.2, 0.4, 1.5, -0.3;  // units/s, rad/s: 2.6° over the readout
  const KeyframeRows rows(Motion(velocity), kCamera, kCamera);
  const std::vector<Candidate> rectified = RectifiedCandidates();
  const std::vector<Candidate> raw = InRawRows(rectified, rows, RawImage(0));
  double largest_shift_px = 0;
  for (const Candidate& c : raw) {
    ASSERT_GE(std::min(c.x, c.y), kCandidateMargin);
    ASSERT_LT(c.x, kCamera.width - kCandidateMargin);
    ASSERT_LT(c.y, kCamera.height - kCandidateMargin);
    const Vec3 X = rows.BackProject(c.x, c.y, c.idepth);
    const double x = kCamera.fx * X.x() / X.z() + kCamera.cx;
    const double y = kCamera.fy * X.y() / X.z() + kCamera.cy;
    largest_shift_px = std::max(largest_shift_px, std::hypot(x - c.x, y - c.y));
    // The raw pixel is the nearest integer one (half a pixel of the surface's slope at most).
    ASSERT_NEAR(1.0 / X.z(), SurfaceIdepth(x, y), 4e-3) << c.x << "," << c.y;
    // The variance relative to the inverse depth² is the rectified one's.
    const double rho = SurfaceIdepth(x, y);
    EXPECT_NEAR(c.idepth_var / (c.idepth * c.idepth) * rho * rho / 1e-4, 1.0, 0.03);
  }
  // Only those moved across the margin are left out.
  EXPECT_GT(raw.size(), rectified.size() * 9 / 10);
  EXPECT_GT(largest_shift_px, 3.0);  // the motion moves the bottom rows by several pixels
}

// Of a cell's candidates, the one where the raw image's gradient is strongest stays: here the
// rightmost of three, whichever order they come in.
TEST(InRawRows, OfEachCellTheStrongestRawGradientIsKept) {
  const KeyframeRows rows(Motion(Vec6::Zero()), kCamera, kCamera);
  const float rho = 0.5f;
  const std::vector<Candidate> rectified = {{50, 60, rho, 1e-4f, 0},  {200, 60, rho, 1e-4f, 0},
                                            {120, 60, rho, 1e-4f, 0}, {30, 90, rho, 1e-4f, 1},
                                            {90, 90, rho, 1e-4f, 2},  {20, 90, rho, 1e-4f, 2}};
  const std::vector<Candidate> raw = InRawRows(rectified, rows, RawImage(1.0));
  ASSERT_EQ(raw.size(), 3u);
  EXPECT_EQ(raw[0].x, 200);
  EXPECT_EQ(raw[0].cell, 0);
  EXPECT_EQ(raw[1].x, 30);
  EXPECT_EQ(raw[2].x, 90);
}

}  // namespace
}  // namespace rsslam::window
