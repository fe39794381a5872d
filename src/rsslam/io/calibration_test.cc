#include "rsslam/io/calibration.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "rsslam/image/image_io.h"
#include "rsslam/util/error.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

std::string Fixture(const std::string& name) {
  return (testing::SourceDir() / "tests" / "fixtures" / "calib" / name).string();
}

Calibration Load(const std::string& name) { return LoadCalibration(Fixture(name)); }

void ExpectSpec(const Calibration& c, CameraModelType type, int w, int h, double fx, double fy,
                double cx, double cy, const std::vector<double>& d, double tol = 1e-12) {
  ASSERT_NE(c.input, nullptr);
  const CameraModelSpec& s = c.input->spec();
  EXPECT_EQ(s.type, type);
  EXPECT_EQ(s.width, w);
  EXPECT_EQ(s.height, h);
  EXPECT_NEAR(s.fx, fx, tol);
  EXPECT_NEAR(s.fy, fy, tol);
  EXPECT_NEAR(s.cx, cx, tol);
  EXPECT_NEAR(s.cy, cy, tol);
  ASSERT_EQ(s.distortion.size(), d.size());
  for (size_t i = 0; i < d.size(); ++i) EXPECT_DOUBLE_EQ(s.distortion[i], d[i]);
}

const std::vector<double> kEurocDist = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
const std::vector<double> kFisheyeDist = {0.0034823894, 0.00071503484, -0.0020532361,
                                          0.00020293673};

// ---- camera.txt ----

TEST(CameraTxt, LsdSlamOpenCvLineWithCrop) {
  const Calibration c = Load("lsd_opencv.txt");
  EXPECT_EQ(c.format, CalibrationFormat::kCameraTxt);
  // Pixel values are used as they are (no −0.5).
  ExpectSpec(c, CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375, kEurocDist);
  EXPECT_EQ(c.output_choice.mode, UndistortOutput::Mode::kCrop);
  EXPECT_EQ(c.output.width, 640);
  EXPECT_EQ(c.output.height, 480);
  EXPECT_EQ(c.MakeUndistorter().valid_fraction(), 1.0);
  EXPECT_TRUE(c.rolling_shutter.is_global_shutter());
}

TEST(CameraTxt, RelativeFovLineWithFull) {
  const Calibration c = Load("lsd_fov_relative.txt");
  // fx = 0.546875 · 640, cx = 0.5 · 640 − 0.5 (pixel-centre convention).
  ExpectSpec(c, CameraModelType::kFov, 640, 480, 350.0, 0.729167 * 480, 319.5, 239.5, {0.9});
  EXPECT_EQ(c.output_choice.mode, UndistortOutput::Mode::kFull);
  const double v = c.MakeUndistorter().valid_fraction();
  EXPECT_GT(v, 0.5);
  EXPECT_LT(v, 1.0);
}

TEST(CameraTxt, RelativePinholeWithExplicitRelativeOutput) {
  const Calibration c = Load("lsd_pinhole_relative_explicit.txt");
  ExpectSpec(c, CameraModelType::kPinhole, 640, 480, 500.0, 1.0416667 * 480, 319.5, 239.5, {});
  EXPECT_EQ(c.output_choice.mode, UndistortOutput::Mode::kExplicit);
  EXPECT_EQ(c.output.width, 320);
  EXPECT_EQ(c.output.height, 240);
  EXPECT_DOUBLE_EQ(c.output.fx, 0.5 * 320);
  EXPECT_DOUBLE_EQ(c.output.fy, 0.666667 * 240);
  EXPECT_DOUBLE_EQ(c.output.cx, 0.5 * 320 - 0.5);
  EXPECT_DOUBLE_EQ(c.output.cy, 0.5 * 240 - 0.5);
  EXPECT_FALSE(c.undistortion_is_identity());
}

TEST(CameraTxt, TwoLinePinholeIsTheIdentity) {
  const Calibration c = Load("two_line_pinhole.txt");
  ExpectSpec(c, CameraModelType::kPinhole, 640, 480, 500, 505, 319.5, 239.5, {});
  EXPECT_TRUE(c.undistortion_is_identity());
  EXPECT_TRUE(c.MakeUndistorter().is_identity());
}

TEST(CameraTxt, DsoPrefixes) {
  {
    const Calibration c = Load("dso_pinhole.txt");
    ExpectSpec(c, CameraModelType::kPinhole, 640, 480, 500, 505, 319.5, 239.5, {});
    EXPECT_TRUE(c.undistortion_is_identity());
  }
  {
    const Calibration c = Load("dso_radtan.txt");
    ExpectSpec(c, CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375,
               kEurocDist);
    // "none" keeps K, rescaled to the 376 × 240 output with pixel centres.
    EXPECT_EQ(c.output_choice.mode, UndistortOutput::Mode::kKeepK);
    EXPECT_DOUBLE_EQ(c.output.fx, 458.654 / 2);
    EXPECT_DOUBLE_EQ(c.output.cx, (367.215 + 0.5) / 2 - 0.5);
  }
  {
    const Calibration c = Load("dso_fov_pixels.txt");
    ExpectSpec(c, CameraModelType::kFov, 640, 480, 350, 352, 320, 240, {0.9});
    EXPECT_EQ(c.MakeUndistorter().valid_fraction(), 1.0);
  }
  {
    const Calibration c = Load("dso_equidistant_relative.txt");
    ExpectSpec(c, CameraModelType::kEquidistant, 512, 512, 300, 300, 255.5, 255.5, kFisheyeDist);
  }
  {
    const Calibration c = Load("dso_kannala_brandt.txt");
    ExpectSpec(c, CameraModelType::kEquidistant, 512, 512, 300, 300, 255.5, 255.5, kFisheyeDist);
    EXPECT_DOUBLE_EQ(c.output.fx, 0.3 * 400);
    EXPECT_DOUBLE_EQ(c.output.cx, 0.5 * 400 - 0.5);
  }
}

// A readout line after the size (line 3) or after the output (line 5), in seconds, with an
// optional row order.
TEST(CameraTxt, RollingShutterLine) {
  const Calibration c = Load("camera_txt_rolling_shutter.txt");
  ExpectSpec(c, CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375, kEurocDist);
  EXPECT_EQ(c.output_choice.mode, UndistortOutput::Mode::kCrop);
  EXPECT_EQ(c.rolling_shutter.readout_s, 0.030);
  EXPECT_EQ(c.rolling_shutter.row_order, RowOrder::kBottomToTop);
  const Calibration s = Load("camera_txt_rolling_shutter_short.txt");
  ExpectSpec(s, CameraModelType::kPinhole, 640, 480, 500, 505, 319.5, 239.5, {});
  EXPECT_EQ(s.rolling_shutter.readout_s, 0.0185);
  EXPECT_EQ(s.rolling_shutter.row_order, RowOrder::kTopToBottom);
  EXPECT_TRUE(s.undistortion_is_identity());
}

// ---- Kalibr ----

TEST(Kalibr, LineDelayInSecondsByItsUnitName) {
  const Calibration c = Load("kalibr_line_delay_s.yaml");
  EXPECT_NEAR(c.rolling_shutter.readout_s, 4.0e-5 * 480, 1e-15);  // per row × height
}

TEST(Kalibr, EquidistantWithLineDelayAndExtrinsics) {
  const Calibration c = Load("kalibr_camchain_rs.yaml");
  EXPECT_EQ(c.format, CalibrationFormat::kKalibr);
  ExpectSpec(c, CameraModelType::kEquidistant, 512, 512, 300, 301.5, 255.5, 256.25, kFisheyeDist);
  EXPECT_NEAR(c.rolling_shutter.readout_s, 2.9e-5 * 512, 1e-15);  // line_delay × height
  ASSERT_TRUE(c.T_body_cam);
  // T_body_cam = T_cam_imu⁻¹: R = [0 -1 0; 1 0 0; 0 0 1], t = (0.05, -0.02, 0.01).
  EXPECT_LT((c.T_body_cam->translation() - Vec3(0.02, 0.05, -0.01)).norm(), 1e-12);
  EXPECT_LT((c.T_body_cam->so3() * Vec3(1, 0, 0) - Vec3(0, -1, 0)).norm(), 1e-12);
  EXPECT_FALSE(c.frame_rate_hz);
}

TEST(Kalibr, RadTanWithLineDelayNanoseconds) {
  const Calibration c = Load("kalibr_camchain_ns.yaml");
  ExpectSpec(c, CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375, kEurocDist);
  EXPECT_NEAR(c.rolling_shutter.readout_s, 31250e-9 * 480, 1e-15);
  EXPECT_FALSE(c.T_body_cam);
}

TEST(Kalibr, FovGlobalShutter) {
  const Calibration c = Load("kalibr_fov_gs.yaml");
  ExpectSpec(c, CameraModelType::kFov, 640, 480, 350, 352, 320, 240, {0.9});
  EXPECT_TRUE(c.rolling_shutter.is_global_shutter());
}

// ---- OpenCV ----

TEST(OpenCvYaml, FileStorageOutputWithOpencvMatrixTags) {
  const Calibration c = Load("opencv_calibration.yaml");
  EXPECT_EQ(c.format, CalibrationFormat::kOpenCv);
  ExpectSpec(c, CameraModelType::kRadTan, 640, 480, 520.01, 518.03, 321.05, 238.07,
             {-0.3, 0.12, 1e-3, -5e-4, -0.02});
}

TEST(OpenCvYaml, RosCameraInfo) {
  const Calibration c = Load("ros_camera_info.yaml");
  ExpectSpec(c, CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375,
             {kEurocDist[0], kEurocDist[1], kEurocDist[2], kEurocDist[3], 0.0});
}

TEST(OpenCvYaml, Fisheye) {
  const Calibration c = Load("opencv_fisheye.yaml");
  ExpectSpec(c, CameraModelType::kEquidistant, 512, 512, 300, 300, 255.5, 255.5, kFisheyeDist);
  // OpenCV's calibration sample flags the fisheye model instead of naming it.
  const Calibration f = Load("opencv_fisheye_model_flag.yaml");
  ExpectSpec(f, CameraModelType::kEquidistant, 512, 512, 300, 300, 255.5, 255.5, kFisheyeDist);
}

TEST(OpenCvYaml, RollingShutterNode) {
  const Calibration c = Load("opencv_rolling_shutter.yaml");
  ExpectSpec(c, CameraModelType::kRadTan, 640, 480, 520.01, 518.03, 321.05, 238.07,
             {-0.3, 0.12, 1e-3, -5e-4, -0.02});
  EXPECT_EQ(c.rolling_shutter.readout_s, 0.025);
  ASSERT_TRUE(c.frame_rate_hz);
  EXPECT_EQ(*c.frame_rate_hz, 30.0);
  EXPECT_NEAR(c.rolling_shutter.inter_frame_delay_s, 1.0 / 30 - 0.025, 1e-15);  // eq. 2.6
}

// ---- EuRoC ----

void ExpectEurocCam0(const Calibration& c) {
  EXPECT_EQ(c.format, CalibrationFormat::kEuroc);
  ExpectSpec(c, CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375, kEurocDist);
  ASSERT_TRUE(c.frame_rate_hz);
  EXPECT_EQ(*c.frame_rate_hz, 20.0);
  ASSERT_TRUE(c.T_body_cam);
  EXPECT_LT(
      (c.T_body_cam->translation() - Vec3(-0.0216401454975, -0.064676986768, 0.00981073058949))
          .norm(),
      1e-12);
  // The camera's optical axis (z) in the body frame is the third column of R_BS.
  EXPECT_LT(
      (c.T_body_cam->so3() * Vec3(0, 0, 1) - Vec3(0.00414029679422, 0.025715529948, 0.999660727178))
          .norm(),
      1e-6);
  EXPECT_TRUE(c.rolling_shutter.is_global_shutter());
  EXPECT_DOUBLE_EQ(c.rolling_shutter.inter_frame_delay_s, 0.05);  // 1/f = t_r + t_d
}

TEST(EurocYaml, SensorYamlFixture) { ExpectEurocCam0(Load("euroc_cam0_sensor.yaml")); }

// rate_hz is the frame rate the block's readout is held to: t_d = 1/f − t_r (eq. 2.6).
TEST(EurocYaml, RollingShutterNode) {
  const Calibration c = Load("euroc_rolling_shutter.yaml");
  EXPECT_EQ(c.rolling_shutter.readout_s, 0.032);
  ASSERT_TRUE(c.frame_rate_hz);
  EXPECT_EQ(*c.frame_rate_hz, 20.0);
  EXPECT_NEAR(c.rolling_shutter.inter_frame_delay_s, 0.05 - 0.032, 1e-15);
}

TEST(EurocYaml, RealMicroSequenceLoadsAndUndistorts) {
  RSSLAM_REQUIRE_DATA("euroc-v101-micro95");
  const std::filesystem::path cam0 =
      testing::SharedDataDir() / "euroc-v101-micro95" / "mav0" / "cam0";
  const Calibration c = LoadCalibration((cam0 / "sensor.yaml").string());
  ExpectEurocCam0(c);
  std::vector<std::filesystem::path> images;
  for (const auto& e : std::filesystem::directory_iterator(cam0 / "data")) {
    if (e.path().extension() == ".png") images.push_back(e.path());
  }
  ASSERT_FALSE(images.empty());
  std::sort(images.begin(), images.end());
  const ImageF in = LoadImageGrey(images.front().string()).grey;
  ASSERT_EQ(in.width(), 752);
  ASSERT_EQ(in.height(), 480);

  Calibration crop = c;
  UndistortOutput choice;
  choice.mode = UndistortOutput::Mode::kCrop;
  ASSERT_TRUE(crop.SetOutput(choice));
  for (const Calibration* cal : {&c, static_cast<const Calibration*>(&crop)}) {
    const Undistorter und = cal->MakeUndistorter();
    const ImageF out = und.Undistort(in);
    EXPECT_EQ(out.width(), cal->output.width);
    // Barrel distortion: keeping K or cropping, every output pixel sees the input.
    EXPECT_GT(und.valid_fraction(), 0.99);
    double mean_in = 0, mean_out = 0;
    for (int y = 0; y < in.height(); ++y)
      for (int x = 0; x < in.width(); ++x) mean_in += in(x, y);
    for (int y = 0; y < out.height(); ++y)
      for (int x = 0; x < out.width(); ++x) mean_out += out(x, y);
    mean_in /= in.width() * in.height();
    mean_out /= out.width() * out.height();
    EXPECT_NEAR(mean_out, mean_in, 0.25 * mean_in);
  }
  choice.mode = UndistortOutput::Mode::kFull;
  ASSERT_TRUE(crop.SetOutput(choice));
  const double full_valid = crop.MakeUndistorter().valid_fraction();
  EXPECT_GT(full_valid, 0.7);
  EXPECT_LT(full_valid, 1.0);
}

// ---- project YAML ----

TEST(ProjectYaml, RollingShutterWithFrameRate) {
  const Calibration c = Load("project_rs_radtan.yaml");
  EXPECT_EQ(c.format, CalibrationFormat::kProject);
  ExpectSpec(c, CameraModelType::kRadTan, 752, 480, 458.654, 457.296, 367.215, 248.375, kEurocDist);
  EXPECT_EQ(c.rolling_shutter.readout_s, 0.030);
  ASSERT_TRUE(c.frame_rate_hz);
  EXPECT_EQ(*c.frame_rate_hz, 30.0);
  EXPECT_NEAR(c.rolling_shutter.inter_frame_delay_s, 1.0 / 30 - 0.030, 1e-15);  // eq. 2.6
  EXPECT_EQ(c.rolling_shutter.row_order, RowOrder::kTopToBottom);
}

TEST(ProjectYaml, InterFrameDelayAndBottomToTop) {
  const Calibration c = Load("project_fov_td.yaml");
  ExpectSpec(c, CameraModelType::kFov, 640, 480, 350, 352, 320, 240, {0.9});
  EXPECT_EQ(c.rolling_shutter.inter_frame_delay_s, 0.0033);
  EXPECT_EQ(c.rolling_shutter.row_order, RowOrder::kBottomToTop);
  ASSERT_TRUE(c.frame_rate_hz);
  EXPECT_NEAR(*c.frame_rate_hz, 1.0 / 0.0333, 1e-9);
}

TEST(ProjectYaml, GlobalShutterPinholeIsTheIdentity) {
  const Calibration c = Load("project_gs_pinhole.yaml");
  ExpectSpec(c, CameraModelType::kPinhole, 640, 480, 500, 500, 319.5, 239.5, {});
  EXPECT_TRUE(c.rolling_shutter.is_global_shutter());
  EXPECT_FALSE(c.frame_rate_hz);
  EXPECT_TRUE(c.undistortion_is_identity());
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ProjectYaml, WriterEmitsTheDocumentedFormat) {
  const std::string out = (testing::ScratchDir("calib_writer") / "gs.yaml").string();
  WriteProjectCalibration(out, Load("project_gs_pinhole.yaml"));
  EXPECT_EQ(ReadText(out), ReadText(Fixture("project_gs_pinhole.yaml")));
}

TEST(ProjectYaml, EveryFormatRoundTripsThroughTheWriter) {
  const std::filesystem::path dir = testing::ScratchDir("calib_roundtrip");
  for (const char* name :
       {"lsd_opencv.txt", "lsd_fov_relative.txt", "dso_kannala_brandt.txt",
        "kalibr_camchain_rs.yaml", "kalibr_camchain_ns.yaml", "opencv_calibration.yaml",
        "euroc_cam0_sensor.yaml", "project_rs_radtan.yaml", "project_fov_td.yaml",
        "project_gs_pinhole.yaml", "camera_txt_rolling_shutter.txt", "kalibr_line_delay_s.yaml",
        "opencv_rolling_shutter.yaml", "euroc_rolling_shutter.yaml"}) {
    SCOPED_TRACE(name);
    const Calibration a = Load(name);
    const std::string path = (dir / (std::string(name) + ".rsslam.yaml")).string();
    WriteProjectCalibration(path, a);
    const Calibration b = LoadCalibration(path);
    EXPECT_EQ(b.format, CalibrationFormat::kProject);
    const CameraModelSpec &sa = a.input->spec(), &sb = b.input->spec();
    EXPECT_EQ(sa.type, sb.type);
    EXPECT_EQ(sa.width, sb.width);
    EXPECT_EQ(sa.height, sb.height);
    EXPECT_EQ(sa.fx, sb.fx);  // exact: numbers are written to read back bit-identical
    EXPECT_EQ(sa.fy, sb.fy);
    EXPECT_EQ(sa.cx, sb.cx);
    EXPECT_EQ(sa.cy, sb.cy);
    EXPECT_EQ(sa.distortion, sb.distortion);
    EXPECT_EQ(a.rolling_shutter.readout_s, b.rolling_shutter.readout_s);
    EXPECT_NEAR(a.rolling_shutter.inter_frame_delay_s, b.rolling_shutter.inter_frame_delay_s,
                1e-15);
    EXPECT_EQ(a.rolling_shutter.row_order, b.rolling_shutter.row_order);
    EXPECT_EQ(a.frame_rate_hz.has_value(), b.frame_rate_hz.has_value());
    if (a.frame_rate_hz && b.frame_rate_hz) {
      EXPECT_EQ(*a.frame_rate_hz, *b.frame_rate_hz);
    }
  }
}

// ---- bad input: every file names the line and what was expected ----

struct BadCase {
  const char* file;
  int line;
  const char* expected;  // a substring of the message
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.file; }

class BadCalibration : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadCalibration, ReportsFileLineAndExpectation) {
  const BadCase& c = GetParam();
  const std::string path = Fixture(c.file);
  try {
    LoadCalibration(path);
    ADD_FAILURE() << c.file << " was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.expected), std::string::npos) << e.what();
    const std::string prefix =
        c.line > 0 ? path + ":" + std::to_string(c.line) + ": " : path + ": ";
    EXPECT_EQ(std::string(e.what()).rfind(prefix, 0), 0u) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, BadCalibration,
    ::testing::Values(
        BadCase{"bad_unknown_model.txt", 1, "unknown camera model 'Omni'"},
        BadCase{"bad_count.txt", 1, "found 6"},
        BadCase{"bad_dso_radtan_count.txt", 1, "RadTan fx fy cx cy k1 k2 p1 p2', found 5 numbers"},
        BadCase{"bad_negative_focal.txt", 1, "focal lengths must be positive"},
        BadCase{"bad_zero_focal.txt", 1, "focal lengths must be positive"},
        BadCase{"bad_absurd_focal.txt", 1, "absurdly large"},
        BadCase{"bad_nan.txt", 1, "expected a finite number for camera parameter 2"},
        BadCase{"bad_truncated.txt", 2, "file ends after line 1"},
        BadCase{"bad_truncated_output.txt", 4, "file ends after line 3"},
        BadCase{"bad_output_mode.txt", 3, "expected crop, full, none or 'fx fy cx cy 0'"},
        BadCase{"bad_size.txt", 2, "'width height', found 1 fields"},
        BadCase{"bad_explicit_nonzero.txt", 3, "expected 0 as the 5th value"},
        BadCase{"bad_extra_line.txt", 5, "unknown keyword 'extra'"},
        BadCase{"bad_empty.txt", 0, "empty calibration file"},
        BadCase{"bad_inf.txt", 1, "expected a finite number for camera parameter 8"},
        BadCase{"bad_project_inf.yaml", 7, "expected a finite number for distortion element 2"},
        BadCase{"bad_crop_impossible.txt", 3, "no usable pinhole output camera"},
        BadCase{"bad_huge_output.txt", 4, "below 1e8 pixels"},
        BadCase{"bad_kalibr_omni.yaml", 2, "unsupported camera_model 'omni'"},
        BadCase{"bad_kalibr_camera_index_overflow.yaml", 1, "expected camN with N a camera index"},
        BadCase{"bad_kalibr_negative_line_delay.yaml", 7, "readout time must be in [0, 1] s"},
        BadCase{"bad_kalibr_missing_intrinsics.yaml", 1, "missing key 'intrinsics:'"},
        BadCase{"bad_kalibr_distortion_count.yaml", 5, "4 or 5 distortion parameters, found 3"},
        BadCase{"bad_opencv_skew.yaml", 4, "skew"},
        BadCase{"bad_opencv_missing_height.yaml", 2, "missing key 'image_height:'"},
        BadCase{"bad_opencv_rational.yaml", 9, "coefficient 6"},
        BadCase{"bad_euroc_tbs_count.yaml", 10, "expected 16 numbers for T_BS data, found 15"},
        BadCase{"bad_euroc_distortion_model.yaml", 20,
                "unknown distortion_model 'omnidirectional'"},
        BadCase{"bad_project_unknown_key.yaml", 4, "unknown key 'widht' in camera"},
        BadCase{"bad_project_unknown_model.yaml", 3, "unknown model 'omni'"},
        BadCase{"bad_project_readout_too_long.yaml", 9, "longer than the frame interval"},
        BadCase{"bad_project_negative_readout.yaml", 9, "expected readout_time_s >= 0"},
        BadCase{"bad_project_missing_height.yaml", 2, "missing key 'height:'"},
        BadCase{"bad_project_distortion_count.yaml", 7,
                "radtan takes 4 or 5 distortion parameters, found 3"},
        BadCase{"bad_project_nan.yaml", 6, "intrinsics [fx, fy, cx, cy] element 2"},
        BadCase{"bad_project_zero_focal.yaml", 6, "focal lengths must be positive"},
        BadCase{"bad_project_row_order.yaml", 11,
                "unknown row_order 'left_to_right' (expected top_to_bottom, bottom_to_top)"},
        BadCase{"bad_project_malformed.yaml", 7, "malformed YAML"},  // where yaml-cpp notices
        BadCase{"bad_project_width_float.yaml", 4, "expected an integer for width"},
        BadCase{"bad_project_td_and_rate.yaml", 10, "disagrees"},
        BadCase{"bad_project_delay_too_short.yaml", 10, "at least 10 us"},
        BadCase{"bad_project_tiny_focal.yaml", 6, "at least 1 pixel"},
        BadCase{"bad_unrecognised.yaml", 1, "unrecognised calibration"},
        BadCase{"bad_kalibr_two_line_delays.yaml", 8, "expected only one of line_delay"},
        BadCase{"bad_euroc_readout_too_long.yaml", 8, "longer than the frame interval"},
        BadCase{"bad_euroc_rate_disagrees.yaml", 9, "disagrees with the file's frame rate"},
        BadCase{"bad_opencv_fisheye_conflict.yaml", 4, "contradicts fisheye_model"},
        BadCase{"bad_txt_readout_not_last.txt", 4, "must be the last line"},
        BadCase{"bad_txt_readout_too_long.txt", 3, "readout time must be in [0, 1] s"}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      std::string n = info.param.file;
      std::replace_if(
          n.begin(), n.end(), [](char ch) { return !std::isalnum(ch); }, '_');
      return n;
    });

// Mutated fixtures (characters replaced, deleted or inserted, lines dropped, files cut short)
// must be accepted or rejected with an InputError, never crash or fail an internal check.
TEST(LoadCalibration, MutatedFilesNeverCrash) {
  const std::filesystem::path dir = testing::ScratchDir("calib_mutations");
  std::mt19937 rng(1234);
  const std::string alphabet = "0123456789.-+e:[], \n#abcnfiz";
  int rejected = 0, total = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(testing::SourceDir() / "tests" / "fixtures" / "calib")) {
    const std::string original = ReadText(entry.path().string());
    if (original.empty()) continue;
    for (int m = 0; m < 12; ++m) {
      std::string text = original;
      const int edits = 1 + static_cast<int>(rng() % 3);
      for (int e = 0; e < edits && !text.empty(); ++e) {
        const size_t pos = rng() % text.size();
        switch (rng() % 4) {
          case 0:
            text[pos] = alphabet[rng() % alphabet.size()];
            break;
          case 1:
            text.erase(pos, 1 + rng() % 8);
            break;
          case 2:
            text.insert(pos, 1, alphabet[rng() % alphabet.size()]);
            break;
          case 3:
            text.resize(pos);
            break;
        }
      }
      const std::string path =
          (dir / ("m" + std::to_string(total) + entry.path().extension().string())).string();
      std::ofstream(path) << text;
      ++total;
      try {
        const Calibration c = LoadCalibration(path);
        EXPECT_EQ(c.input->spec().Problem(), "") << path;
        EXPECT_EQ(c.output.Problem(), "") << path;
      } catch (const InputError& e) {
        EXPECT_EQ(e.file(), path);
        ++rejected;
      } catch (const std::exception& e) {
        ADD_FAILURE() << path << ": not an InputError: " << e.what() << "\n" << text;
      }
    }
  }
  EXPECT_GT(total, 500);
  EXPECT_GT(rejected, total / 4);  // the mutations do break most files
}

TEST(LoadCalibration, MissingFileIsAnInputError) {
  EXPECT_THROW(LoadCalibration(Fixture("does_not_exist.yaml")), InputError);
}

}  // namespace
}  // namespace rsslam
