#include "rsslam/camera/camera_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <random>
#include <vector>

#include "rsslam/camera/example_calibrations.h"
#include "rsslam/util/error.h"

namespace rsslam {
namespace {

constexpr auto Spec = MakeCameraSpec;

// Realistic calibrations of each model (example_calibrations.h; a k3 lens; an FOV lens).
std::vector<CameraModelSpec> TestSpecs() {
  return {
      Spec(CameraModelType::kPinhole, 640, 480, 500, 505, 319.5, 239.5, {}),
      EurocCam0Spec(),
      Spec(CameraModelType::kRadTan, 640, 480, 520, 518, 321, 238,
           {-0.3, 0.12, 0.001, -0.0005, -0.02}),
      Spec(CameraModelType::kFov, 640, 480, 350, 352, 320, 240, {0.9}),
      RsViLikeFisheyeSpec(),
  };
}

TEST(CameraModel, UnprojectProjectRoundTripOverWholeImage) {
  for (const CameraModelSpec& spec : TestSpecs()) {
    SCOPED_TRACE(CameraModelTypeName(spec.type));
    const auto cam = MakeCameraModel(spec);
    double max_err = 0;
    int failures = 0;
    for (int y = 0; y < spec.height; ++y) {
      for (int x = 0; x < spec.width; ++x) {
        const Vec2 px(x, y);
        const auto ray = cam->Unproject(px);
        if (!ray) {
          ++failures;
          continue;
        }
        const auto back = cam->Project(*ray * 3.7);
        if (!back) {
          ++failures;
          continue;
        }
        max_err = std::max(max_err, (*back - px).norm());
      }
    }
    EXPECT_EQ(failures, 0);
    EXPECT_LT(max_err, 1e-6);
  }
}

TEST(CameraModel, ProjectJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u01(0, 1);
  for (const CameraModelSpec& spec : TestSpecs()) {
    SCOPED_TRACE(CameraModelTypeName(spec.type));
    const auto cam = MakeCameraModel(spec);
    for (int i = 0; i < 200; ++i) {
      // Points seen anywhere in the image (including the centre, where series are used).
      const Vec2 px = i == 0 ? Vec2(spec.cx, spec.cy)
                             : Vec2(u01(rng) * (spec.width - 1), u01(rng) * (spec.height - 1));
      const Vec3 p = *cam->Unproject(px) * (0.5 + 4.5 * u01(rng));
      Mat23 j;
      ASSERT_TRUE(cam->Project(p, &j));
      Mat23 j_fd;
      const double h = 1e-6 * p.z();
      for (int k = 0; k < 3; ++k) {
        Vec3 dp = Vec3::Zero();
        dp[k] = h;
        j_fd.col(k) = (*cam->Project(p + dp) - *cam->Project(p - dp)) / (2 * h);
      }
      EXPECT_LT((j - j_fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, j.cwiseAbs().maxCoeff()))
          << "at pixel " << px.transpose() << "\n"
          << j << "\nvs\n"
          << j_fd;
    }
  }
}

TEST(CameraModel, UnprojectJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u01(0, 1);
  for (const CameraModelSpec& spec : TestSpecs()) {
    SCOPED_TRACE(CameraModelTypeName(spec.type));
    const auto cam = MakeCameraModel(spec);
    for (int i = 0; i < 200; ++i) {
      const Vec2 px = i == 0 ? Vec2(spec.cx, spec.cy)
                             : Vec2(u01(rng) * (spec.width - 1), u01(rng) * (spec.height - 1));
      Mat32 j;
      ASSERT_TRUE(cam->Unproject(px, &j));
      Mat32 j_fd;
      const double h = 1e-3;
      for (int k = 0; k < 2; ++k) {
        Vec2 d = Vec2::Zero();
        d[k] = h;
        j_fd.col(k) = (*cam->Unproject(px + d) - *cam->Unproject(px - d)) / (2 * h);
      }
      EXPECT_LT((j - j_fd).cwiseAbs().maxCoeff(), 1e-6 * j.cwiseAbs().maxCoeff())
          << "at pixel " << px.transpose();
      EXPECT_EQ(j.row(2).squaredNorm(), 0.0);
    }
  }
}

std::vector<Vec3> SamplePoints(const CameraModel& cam) {
  std::vector<Vec3> pts;
  for (int y = 0; y < cam.height(); y += 37)
    for (int x = 0; x < cam.width(); x += 41) pts.push_back(*cam.Unproject(Vec2(x, y)) * 2.0);
  return pts;
}

TEST(CameraModel, RadTanMatchesOpenCvProjectPoints) {
  for (const CameraModelSpec& spec : TestSpecs()) {
    if (spec.type != CameraModelType::kRadTan) continue;
    const auto cam = MakeCameraModel(spec);
    std::vector<cv::Point3d> obj;
    const std::vector<Vec3> pts = SamplePoints(*cam);
    for (const Vec3& p : pts) obj.emplace_back(p.x(), p.y(), p.z());
    const cv::Matx33d k(spec.fx, 0, spec.cx, 0, spec.fy, spec.cy, 0, 0, 1);
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, spec.distortion, img);
    for (size_t i = 0; i < pts.size(); ++i) {
      const Vec2 ours = *cam->Project(pts[i]);
      EXPECT_NEAR(ours.x(), img[i].x, 1e-9);
      EXPECT_NEAR(ours.y(), img[i].y, 1e-9);
    }
  }
}

TEST(CameraModel, EquidistantMatchesOpenCvFisheye) {
  const CameraModelSpec spec = TestSpecs()[4];
  const auto cam = MakeCameraModel(spec);
  std::vector<cv::Point3d> obj;
  const std::vector<Vec3> pts = SamplePoints(*cam);
  for (const Vec3& p : pts) obj.emplace_back(p.x(), p.y(), p.z());
  const cv::Matx33d k(spec.fx, 0, spec.cx, 0, spec.fy, spec.cy, 0, 0, 1);
  std::vector<cv::Point2d> img;
  cv::fisheye::projectPoints(
      obj, img, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k,
      cv::Vec4d(spec.distortion[0], spec.distortion[1], spec.distortion[2], spec.distortion[3]));
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec2 ours = *cam->Project(pts[i]);
    EXPECT_NEAR(ours.x(), img[i].x, 1e-9);
    EXPECT_NEAR(ours.y(), img[i].y, 1e-9);
  }
}

TEST(CameraModel, FovMatchesAtanFormula) {
  // r_d = atan(2 r tan(ω/2)) / ω: at r = 1 / (2 tan(ω/2)) the distorted radius is π / (4ω).
  const double omega = 0.9;
  const auto cam =
      MakeCameraModel(Spec(CameraModelType::kFov, 640, 480, 300, 300, 320, 240, {omega}));
  const double r = 1.0 / (2.0 * std::tan(omega / 2));
  const Vec2 px = *cam->Project(Vec3(r * 0.6, r * 0.8, 1.0));
  const double rd = M_PI / (4 * omega);
  EXPECT_NEAR(px.x(), 320 + 300 * rd * 0.6, 1e-9);
  EXPECT_NEAR(px.y(), 240 + 300 * rd * 0.8, 1e-9);
  // Distorted radii at or beyond π / (2ω) are no ray in front of the camera.
  EXPECT_FALSE(cam->Unproject(Vec2(320 + 300 * (M_PI / (2 * omega)) * 1.001, 240)));
  // ω = 0 is the pinhole camera.
  const auto pin =
      MakeCameraModel(Spec(CameraModelType::kFov, 640, 480, 300, 300, 320, 240, {0.0}));
  EXPECT_NEAR((*pin->Project(Vec3(0.3, -0.2, 1)) - Vec2(410, 180)).norm(), 0.0, 1e-12);
}

TEST(CameraModel, PinholeModelAgreesWithPinholeCamera) {
  const CameraModelSpec spec = TestSpecs()[0];
  const auto cam = MakeCameraModel(spec);
  const PinholeCamera k = cam->pinhole();
  const Vec3 p(0.4, -0.3, 2.5);
  Mat23 j;
  EXPECT_LT((*cam->Project(p, &j) - k.Project(p)).norm(), 1e-12);
  EXPECT_LT((j - k.ProjectJacobian(p)).norm(), 1e-12);
  EXPECT_LT((*cam->Unproject(Vec2(12.5, 400)) - k.Unproject(Vec2(12.5, 400))).norm(), 1e-12);
}

TEST(CameraModel, RejectsPointsOutsideTheDomain) {
  const auto radtan = MakeCameraModel(
      Spec(CameraModelType::kRadTan, 640, 480, 400, 400, 320, 240, {-0.5, 0, 0, 0}));
  // d(r (1 − 0.5 r²))/dr = 1 − 1.5 r² vanishes at r = sqrt(2/3): beyond it points fold back.
  EXPECT_NEAR(radtan->max_radius(), std::sqrt(2.0 / 3.0), 1e-9);
  EXPECT_TRUE(radtan->Project(Vec3(0.8, 0, 1)));
  EXPECT_FALSE(radtan->Project(Vec3(0.85, 0, 1)));
  EXPECT_FALSE(radtan->Project(Vec3(0.1, 0, -1)));
  EXPECT_FALSE(radtan->Project(Vec3(0.1, 0, 0)));
  const auto fisheye = MakeCameraModel(TestSpecs()[4]);
  EXPECT_FALSE(fisheye->Project(Vec3(1, 0, -0.05)));  // 93° off axis
  EXPECT_FALSE(fisheye->Unproject(Vec2(NAN, 3)));
}

TEST(CameraModelSpec, ReportsProblems) {
  CameraModelSpec s = TestSpecs()[1];
  EXPECT_EQ(s.Problem(), "");
  s.fx = -1;
  EXPECT_NE(s.Problem().find("positive"), std::string::npos);
  s.fx = 0;
  EXPECT_NE(s.Problem(), "");
  s.fx = 2e6;
  EXPECT_NE(s.Problem().find("absurd"), std::string::npos);
  s.fx = NAN;
  EXPECT_NE(s.Problem(), "");
  s.fx = 400;
  s.distortion.resize(3);
  EXPECT_NE(s.Problem().find("4 or 5 distortion parameters, found 3"), std::string::npos);
  s.distortion = {0.1, 0, 0, INFINITY};
  EXPECT_NE(s.Problem().find("finite"), std::string::npos);
  CameraModelSpec fov = TestSpecs()[3];
  fov.distortion = {-0.1};
  EXPECT_NE(fov.Problem().find("omega"), std::string::npos);
  EXPECT_THROW(MakeCameraModel(fov), InternalError);
}

TEST(CameraModelType, NamesRoundTrip) {
  for (CameraModelType t : {CameraModelType::kPinhole, CameraModelType::kRadTan,
                            CameraModelType::kFov, CameraModelType::kEquidistant}) {
    EXPECT_EQ(CameraModelTypeFromName(CameraModelTypeName(t)), t);
  }
  EXPECT_FALSE(CameraModelTypeFromName("omni"));
}

}  // namespace
}  // namespace rsslam
