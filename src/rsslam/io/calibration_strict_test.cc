// Every calibration reader is strict the same way: a key or keyword it does not know, in any
// section, is an InputError at its line that names the expected keys and suggests the nearest
// one, never a value silently dropped (a misspelled distortion_coefficients used to give a
// camera without distortion). Each case starts from a file the reader accepts and misspells
// one word in one section.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "rsslam/io/calibration.h"
#include "rsslam/util/error.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

struct Misspelling {
  const char* name;
  const char* ext;
  const char* text;
  int line;
  const char* found;      // the word the message must quote
  const char* suggested;  // the suggestion it must make ("" when the word is not close)
  const char* expected;   // one of the expected keys it must list
};

void PrintTo(const Misspelling& m, std::ostream* os) { *os << m.name; }

std::string WriteCase(const Misspelling& m) {
  const std::string path =
      (testing::ScratchDir(std::string("calib_strict_") + m.name) / (std::string("calib") + m.ext))
          .string();
  std::ofstream(path) << m.text;
  return path;
}

class MisspelledKey : public ::testing::TestWithParam<Misspelling> {};

TEST_P(MisspelledKey, IsRefusedWithTheLineTheExpectedKeysAndASuggestion) {
  const Misspelling& m = GetParam();
  const std::string path = WriteCase(m);
  try {
    LoadCalibration(path);
    ADD_FAILURE() << m.name << " was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), m.line) << what;
    EXPECT_EQ(what.rfind(path + ":" + std::to_string(m.line) + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(std::string("'") + m.found + "'"), std::string::npos) << what;
    if (*m.suggested) {
      EXPECT_NE(what.find(std::string("did you mean '") + m.suggested + "'"), std::string::npos)
          << what;
    } else {
      EXPECT_EQ(what.find("did you mean"), std::string::npos) << what;
    }
    EXPECT_NE(what.find(m.expected), std::string::npos) << what;
  }
}

constexpr char kOpenCvCamera[] =
    "%YAML:1.0\n"
    "image_width: 640\n"
    "image_height: 480\n"
    "camera_matrix: !!opencv-matrix\n"
    "   rows: 3\n"
    "   cols: 3\n"
    "   dt: d\n"
    "   data: [ 520., 0., 321., 0., 518., 238., 0., 0., 1. ]\n";

constexpr char kEurocCamera[] =
    "sensor_type: camera\n"
    "rate_hz: 30\n"
    "resolution: [640, 480]\n"
    "camera_model: pinhole\n"
    "intrinsics: [520, 518, 321, 238]\n"
    "distortion_model: radial-tangential\n"
    "distortion_coefficients: [-0.2, 0.05, 0, 0]\n";

constexpr char kKalibrCamera[] =
    "cam0:\n"
    "  camera_model: pinhole\n"
    "  intrinsics: [520, 518, 321, 238]\n"
    "  distortion_model: radtan\n"
    "  distortion_coeffs: [-0.2, 0.05, 0, 0]\n"
    "  resolution: [640, 480]\n";

const std::string kOpenCv = kOpenCvCamera;
const std::string kEuroc = kEurocCamera;
const std::string kKalibr = kKalibrCamera;
// Kept alive for the test's lifetime: Misspelling holds plain pointers.
const std::string kOpenCvDistortion =
    kOpenCv + "distortion_coeficients: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n" +
    "   data: [ -0.2, 0.05, 0., 0. ]\n";
const std::string kOpenCvMatrixKey =
    kOpenCv + "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n" +
    "   daat: [ -0.2, 0.05, 0., 0. ]\n";
const std::string kOpenCvReadout = kOpenCv + "rolling_shutter:\n   readout_time: 0.03\n";
const std::string kEurocTop = kEuroc + "distortion_coefficents: [0, 0, 0, 0]\n";
const std::string kEurocTbs = kEuroc + "T_BS:\n  colls: 4\n  rows: 4\n  data: [1, 0, 0, 0]\n";
const std::string kEurocReadout = kEuroc + "rolling_shutter:\n  readout_tme_s: 0.02\n";
const std::string kKalibrDelay = kKalibr + "  line_dealy: 3.0e-05\n";
const std::string kKalibrDistortion =
    "cam0:\n  camera_model: pinhole\n  intrinsics: [520, 518, 321, 238]\n"
    "  distortion_model: radtan\n  distortion_coefs: [-0.2, 0.05, 0, 0]\n"
    "  resolution: [640, 480]\n";
const std::string kKalibrTop = kKalibr + "cam0_extra: 1\n";
const std::string kKalibrOtherCamera =
    kKalibr + "cam1:\n  camera_model: pinhole\n  intrinsic: [520, 518, 321, 238]\n";

INSTANTIATE_TEST_SUITE_P(
    EveryReader, MisspelledKey,
    ::testing::Values(
        // camera.txt: the model prefix, the output mode, the readout keyword, the row order.
        Misspelling{"txt_model", ".txt", "RadTna 500 500 320 240 0.1 0 0 0\n640 480\n", 1, "RadTna",
                    "RadTan", "KannalaBrandt"},
        Misspelling{"txt_output", ".txt", "500 500 320 240\n640 480\ncorp\n640 480\n", 3, "corp",
                    "crop", "full"},
        Misspelling{"txt_readout", ".txt", "500 500 320 240\n640 480\nrolling_shuter 0.03\n", 3,
                    "rolling_shuter", "rolling_shutter", "crop"},
        Misspelling{"txt_readout_after_output", ".txt",
                    "500 500 320 240\n640 480\ncrop\n640 480\nrollingshutter 0.03\n", 5,
                    "rollingshutter", "rolling_shutter", "rolling_shutter"},
        Misspelling{"txt_row_order", ".txt",
                    "500 500 320 240\n640 480\nrolling_shutter 0.03 top_to_botom\n", 3,
                    "top_to_botom", "top_to_bottom", "bottom_to_top"},
        // Kalibr: the camera's keys (the line_dealy), another camera's, the top level.
        Misspelling{"kalibr_line_delay", ".yaml", kKalibrDelay.c_str(), 7, "line_dealy",
                    "line_delay", "line_delay_nanoseconds"},
        Misspelling{"kalibr_distortion", ".yaml", kKalibrDistortion.c_str(), 5, "distortion_coefs",
                    "distortion_coeffs", "resolution"},
        Misspelling{"kalibr_other_camera", ".yaml", kKalibrOtherCamera.c_str(), 9, "intrinsic",
                    "intrinsics", "camera_model"},
        Misspelling{"kalibr_top", ".yaml", kKalibrTop.c_str(), 7, "cam0_extra", "", "cam0"},
        // OpenCV: the top level (the distortion_coeficients), a matrix, the readout.
        Misspelling{"opencv_distortion", ".yaml", kOpenCvDistortion.c_str(), 9,
                    "distortion_coeficients", "distortion_coefficients", "camera_matrix"},
        Misspelling{"opencv_matrix", ".yaml", kOpenCvMatrixKey.c_str(), 13, "daat", "data", "cols"},
        Misspelling{"opencv_readout", ".yaml", kOpenCvReadout.c_str(), 10, "readout_time",
                    "readout_time_s", "row_order"},
        // EuRoC: the top level, T_BS, the readout.
        Misspelling{"euroc_top", ".yaml", kEurocTop.c_str(), 8, "distortion_coefficents",
                    "distortion_coefficients", "rate_hz"},
        Misspelling{"euroc_tbs", ".yaml", kEurocTbs.c_str(), 9, "colls", "cols", "rows"},
        Misspelling{"euroc_readout", ".yaml", kEurocReadout.c_str(), 9, "readout_tme_s",
                    "readout_time_s", "frame_rate_hz"},
        // The project's YAML: the top level, the camera, the readout block.
        Misspelling{"project_top", ".yaml",
                    "camera:\n  model: pinhole\n  width: 640\n  height: 480\n"
                    "  intrinsics: [500, 500, 319.5, 239.5]\n  distortion: []\n"
                    "rolling_shuter:\n  readout_time_s: 0.03\n",
                    7, "rolling_shuter", "rolling_shutter", "camera"},
        Misspelling{"project_camera", ".yaml",
                    "camera:\n  model: pinhole\n  widht: 640\n  height: 480\n"
                    "  intrinsics: [500, 500, 319.5, 239.5]\n  distortion: []\n",
                    3, "widht", "width", "intrinsics"},
        Misspelling{"project_readout", ".yaml",
                    "camera:\n  model: pinhole\n  width: 640\n  height: 480\n"
                    "  intrinsics: [500, 500, 319.5, 239.5]\n  distortion: []\n"
                    "rolling_shutter:\n  readout_time_s: 0.03\n  row_oder: top_to_bottom\n",
                    9, "row_oder", "row_order", "inter_frame_delay_s"}),
    [](const ::testing::TestParamInfo<Misspelling>& info) { return std::string(info.param.name); });

// A misspelled format marker (the key that says which format a YAML is) is named too.
TEST(MisspelledKey, AMisspelledFormatMarkerIsNamed) {
  const Misspelling m{"marker",
                      ".yaml",
                      "image_width: 640\nimage_height: 480\ncamera_matrx: [1, 0, 0]\n",
                      3,
                      "camera_matrx",
                      "camera_matrix",
                      "unrecognised calibration"};
  const std::string path = WriteCase(m);
  try {
    LoadCalibration(path);
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_NE(std::string(e.what()).find("did you mean 'camera_matrix'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace rsslam
