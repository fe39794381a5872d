#include "rsslam/camera/undistorter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rsslam/camera/example_calibrations.h"

namespace rsslam {
namespace {

constexpr auto Spec = MakeCameraSpec;

std::shared_ptr<const CameraModel> Euroc() { return MakeCameraModel(EurocCam0Spec()); }
std::shared_ptr<const CameraModel> Fov() {
  return MakeCameraModel(Spec(CameraModelType::kFov, 640, 480, 330, 332, 318, 243, {0.95}));
}
std::shared_ptr<const CameraModel> Fisheye() { return MakeCameraModel(RsViLikeFisheyeSpec()); }

// A grid of Gaussian dots at known normalised-plane positions, rendered into the distorted
// camera: each dot is circular on the normalised plane, so after undistortion it must be a
// circular dot centred exactly where the output pinhole camera projects its position.
struct DotGrid {
  std::vector<Vec2> centres;  // normalised plane
  double sigma = 0;           // normalised plane
};

DotGrid MakeGrid(const CameraModel& cam, double sigma_px) {
  DotGrid g;
  g.sigma = sigma_px / cam.spec().fx;
  const int step = 45;
  for (int y = step; y < cam.height() - step / 2; y += step)
    for (int x = step; x < cam.width() - step / 2; x += step)
      g.centres.push_back(cam.Unproject(Vec2(x + 0.3, y - 0.2))->head<2>());
  return g;
}

ImageF Render(const CameraModel& cam, const DotGrid& grid) {
  // Each dot is drawn only in a window around its projection (it is < 1e-9 of its peak
  // beyond ~6.5 sigma; the window of 8 sigma covers the local distortion scale).
  ImageF img(cam.width(), cam.height());
  const int r = static_cast<int>(std::ceil(8 * grid.sigma * cam.spec().fx));
  for (const Vec2& c : grid.centres) {
    const Vec2 px = *cam.Project(Vec3(c.x(), c.y(), 1.0));
    for (int y = std::max(0, static_cast<int>(px.y()) - r);
         y <= std::min(cam.height() - 1, static_cast<int>(px.y()) + r); ++y)
      for (int x = std::max(0, static_cast<int>(px.x()) - r);
           x <= std::min(cam.width() - 1, static_cast<int>(px.x()) + r); ++x) {
        const auto ray = cam.Unproject(Vec2(x, y));
        if (!ray) continue;
        img(x, y) += static_cast<float>(
            200.0 * std::exp(-(ray->head<2>() - c).squaredNorm() / (2 * grid.sigma * grid.sigma)));
      }
  }
  return img;
}

// Intensity centroid in a window around the brightest pixel near `guess`.
std::optional<Vec2> DotCentre(const ImageF& img, const ImageF& valid, const Vec2& guess, int r) {
  int bx = -1, by = -1;
  float best = -1;
  for (int y = static_cast<int>(guess.y()) - 3; y <= static_cast<int>(guess.y()) + 3; ++y)
    for (int x = static_cast<int>(guess.x()) - 3; x <= static_cast<int>(guess.x()) + 3; ++x) {
      if (x < 0 || y < 0 || x >= img.width() || y >= img.height()) return std::nullopt;
      if (img(x, y) > best) best = img(x, y), bx = x, by = y;
    }
  double sw = 0, sx = 0, sy = 0;
  for (int y = by - r; y <= by + r; ++y)
    for (int x = bx - r; x <= bx + r; ++x) {
      if (x < 0 || y < 0 || x >= img.width() || y >= img.height() || valid(x, y) == 0)
        return std::nullopt;
      sw += img(x, y);
      sx += img(x, y) * x;
      sy += img(x, y) * y;
    }
  return Vec2(sx / sw, sy / sw);
}

// Undistorts the dot grid and returns the largest distance between a dot's measured centre and
// its analytic position in the output camera (and how many dots were measured).
std::pair<double, int> DotError(std::shared_ptr<const CameraModel> cam, const PinholeCamera& out) {
  const DotGrid grid = MakeGrid(*cam, 2.5);
  const Undistorter und(cam, out);
  const ImageF img = und.Undistort(Render(*cam, grid));
  double max_err = 0;
  int n = 0;
  const double sigma_out = grid.sigma * out.fx;
  const int r = static_cast<int>(std::ceil(4 * sigma_out));
  for (const Vec2& c : grid.centres) {
    const Vec2 expected = out.Project(Vec3(c.x(), c.y(), 1.0));
    const auto measured = DotCentre(img, und.valid_mask(), expected, r);
    if (!measured) continue;
    max_err = std::max(max_err, (*measured - expected).norm());
    ++n;
  }
  return {max_err, n};
}

TEST(Undistorter, DotGridLandsOnAnalyticPositions) {
  struct Case {
    std::shared_ptr<const CameraModel> cam;
    UndistortOutput out;
  };
  UndistortOutput crop, full, expl;
  crop.mode = UndistortOutput::Mode::kCrop;
  full.mode = UndistortOutput::Mode::kFull;
  full.width = 800;
  full.height = 560;
  expl.mode = UndistortOutput::Mode::kExplicit;
  expl.width = 500;
  expl.height = 400;
  expl.fx = 260;
  expl.fy = 255;
  expl.cx = 251.3;
  expl.cy = 197.8;
  for (const Case& c : {Case{Euroc(), crop}, Case{Euroc(), full}, Case{Euroc(), expl},
                        Case{Fov(), crop}, Case{Fov(), expl}, Case{Fisheye(), crop}}) {
    SCOPED_TRACE(CameraModelTypeName(c.cam->type()) + " mode " +
                 std::to_string(static_cast<int>(c.out.mode)));
    const PinholeCamera out = ComputeOutputCamera(*c.cam, c.out).value();
    const auto [err, n] = DotError(c.cam, out);
    EXPECT_GT(n, 40);
    EXPECT_LT(err, 0.05);  // measured max 0.026
  }
}

TEST(Undistorter, CropIsValidEverywhereAndMaximal) {
  for (const auto& cam : {Euroc(), Fov(), Fisheye()}) {
    SCOPED_TRACE(CameraModelTypeName(cam->type()));
    UndistortOutput crop;
    crop.mode = UndistortOutput::Mode::kCrop;
    const PinholeCamera out = ComputeOutputCamera(*cam, crop).value();
    const Undistorter und(cam, out);
    EXPECT_EQ(und.valid_fraction(), 1.0);
    // Two output pixels beyond each side, some ray misses the input image.
    auto sees = [&](double u, double v) {
      const auto p = cam->Project(out.Unproject(Vec2(u, v)));
      return p && cam->InImage(*p);
    };
    bool left = true, right = true, top = true, bottom = true;
    for (int v = 0; v < out.height; ++v) {
      left = left && sees(-2.5, v);
      right = right && sees(out.width + 1.5, v);
    }
    for (int u = 0; u < out.width; ++u) {
      top = top && sees(u, -2.5);
      bottom = bottom && sees(u, out.height + 1.5);
    }
    EXPECT_FALSE(left);
    EXPECT_FALSE(right);
    EXPECT_FALSE(top);
    EXPECT_FALSE(bottom);
  }
}

TEST(Undistorter, FullShowsTheWholeInputAndMarksInvalidPixels) {
  const auto cam = Euroc();
  UndistortOutput full;
  full.mode = UndistortOutput::Mode::kFull;
  const PinholeCamera out = ComputeOutputCamera(*cam, full).value();
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  auto add = [&](int x, int y) {
    const Vec2 o = out.Project(*cam->Unproject(Vec2(x, y)));
    min_x = std::min(min_x, o.x());
    max_x = std::max(max_x, o.x());
    min_y = std::min(min_y, o.y());
    max_y = std::max(max_y, o.y());
  };
  for (int x = 0; x < cam->width(); ++x) add(x, 0), add(x, cam->height() - 1);
  for (int y = 0; y < cam->height(); ++y) add(0, y), add(cam->width() - 1, y);
  // Every input pixel centre lands inside the output image, touching its edges.
  EXPECT_NEAR(min_x, -0.5, 1e-6);
  EXPECT_NEAR(max_x, out.width - 0.5, 1e-6);
  EXPECT_NEAR(min_y, -0.5, 1e-6);
  EXPECT_NEAR(max_y, out.height - 0.5, 1e-6);

  Undistorter::Options opt;
  opt.invalid_value = -7.0f;
  const Undistorter und(cam, out, opt);
  // Barrel distortion: the output corners see nothing, the centre sees the input.
  EXPECT_GT(und.valid_fraction(), 0.7);
  EXPECT_LT(und.valid_fraction(), 1.0);
  const ImageF img = und.Undistort(ImageF(cam->width(), cam->height(), 50.0f));
  EXPECT_EQ(und.valid_mask()(0, 0), 0.0f);
  EXPECT_EQ(img(0, 0), -7.0f);
  EXPECT_EQ(und.valid_mask()(out.width / 2, out.height / 2), 1.0f);
  EXPECT_NEAR(img(out.width / 2, out.height / 2), 50.0f, 1e-4);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      ASSERT_EQ(img(x, y) == -7.0f, und.valid_mask()(x, y) == 0.0f) << x << ' ' << y;
    }
}

TEST(Undistorter, PinholeInputWithItsOwnKIsTheIdentity) {
  const std::shared_ptr<const CameraModel> cam =
      MakeCameraModel(Spec(CameraModelType::kPinhole, 64, 48, 50, 50, 31.5, 23.5, {}));
  const PinholeCamera out = ComputeOutputCamera(*cam, UndistortOutput()).value();
  const Undistorter und(cam, out);
  EXPECT_TRUE(und.is_identity());
  ImageF in(64, 48);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) in(x, y) = static_cast<float>(x * 3 + y * 7 % 11);
  const ImageF o = und.Undistort(in);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) ASSERT_EQ(o(x, y), in(x, y));
  EXPECT_EQ(und.valid_fraction(), 1.0);
}

TEST(Undistorter, KeepKRescalesWithPixelCentres) {
  const auto cam = Euroc();
  UndistortOutput keep;
  keep.width = 376;
  keep.height = 240;
  const PinholeCamera out = ComputeOutputCamera(*cam, keep).value();
  EXPECT_DOUBLE_EQ(out.fx, 458.654 / 2);
  // Half size: output pixel x covers input pixels 2x and 2x + 1, centre 2x + 0.5.
  EXPECT_DOUBLE_EQ(out.cx, (367.215 - 0.5) / 2);
  EXPECT_DOUBLE_EQ(out.cy, (248.375 - 0.5) / 2);
}

}  // namespace
}  // namespace rsslam
