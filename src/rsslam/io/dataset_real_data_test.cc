// The dataset readers on the shared real data (skipped with a reason where it is absent).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rsslam/io/dataset.h"
#include "rsslam/util/error.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;

// The copy holds the first 200 images but the full sequence's rgb.txt (2409 lines of data).
TEST(RealData, TumFr3TeddyFirst200) {
  RSSLAM_REQUIRE_DATA("tum-fr3-teddy-first200");
  const fs::path root = testing::SharedDataDir() / "tum-fr3-teddy-first200";
  try {
    OpenDataset(root.string());
    FAIL() << "a listing longer than the images present must be an error by default";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 204) << e.what();  // 3 comment lines + 200 present images
    EXPECT_THAT(e.what(), ::testing::HasSubstr("pass --allow-missing-tail"));
  }

  DatasetOptions opt;
  opt.allow_missing_tail = true;
  Dataset d = OpenDataset(root.string(), opt);
  EXPECT_EQ(d.layout, DatasetLayout::kTumRgbd);
  EXPECT_EQ(d.listed_frames, 200);
  EXPECT_EQ(d.frames->frame_count(), 200);
  EXPECT_EQ(fs::path(d.ground_truth_path), root / "groundtruth.txt");
  EXPECT_EQ(d.ground_truth_kind, GroundTruthKind::kTumCamera);

  DatasetFrame f;
  ASSERT_TRUE(d.frames->Next(&f));
  EXPECT_DOUBLE_EQ(f.t_s, 1341841873.273798);
  EXPECT_EQ(fs::path(f.path), root / "rgb" / "1341841873.273798.png");
  EXPECT_EQ(f.image.width(), 640);
  EXPECT_EQ(f.image.height(), 480);
  EXPECT_EQ(f.channels, 3);
  // Colour to grey with the ITU-R BT.601 weights, at a spread of pixels.
  const cv::Mat bgr = cv::imread(f.path, cv::IMREAD_COLOR);
  ASSERT_FALSE(bgr.empty());
  for (int y = 0; y < 480; y += 97) {
    for (int x = 0; x < 640; x += 131) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      EXPECT_NEAR(f.image(x, y), 0.114 * p[0] + 0.587 * p[1] + 0.299 * p[2], 0.6) << x << "," << y;
    }
  }
  ASSERT_TRUE(d.frames->Next(&f));
  EXPECT_DOUBLE_EQ(f.t_s, 1341841873.305888);

  opt.selection.start_index = 199;
  Dataset last = OpenDataset(root.string(), opt);
  ASSERT_TRUE(last.frames->Next(&f));
  EXPECT_DOUBLE_EQ(f.t_s, 1341841879.970851);
  EXPECT_FALSE(last.frames->Next(&f));
}

TEST(RealData, EurocV101Micro95) {
  RSSLAM_REQUIRE_DATA("euroc-v101-micro95");
  const fs::path root = testing::SharedDataDir() / "euroc-v101-micro95";
  Dataset d = OpenDataset(root.string());
  EXPECT_EQ(d.layout, DatasetLayout::kAsl);
  EXPECT_EQ(d.frames->frame_count(), 95);
  EXPECT_EQ(fs::path(d.sensor_yaml_path), root / "mav0" / "cam0" / "sensor.yaml");
  EXPECT_EQ(d.calibration_kind, CalibrationKind::kAslSensorYaml);

  DatasetFrame f0, f;
  ASSERT_TRUE(d.frames->Next(&f0));
  EXPECT_NEAR(f0.t_s, 1403715273.262142976, 1e-6);
  EXPECT_EQ(fs::path(f0.path), root / "mav0" / "cam0" / "data" / "1403715273262142976.png");
  EXPECT_EQ(f0.image.width(), 752);
  EXPECT_EQ(f0.image.height(), 480);
  EXPECT_EQ(f0.channels, 1);
  const cv::Mat grey = cv::imread(f0.path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(grey.type(), CV_8UC1);
  for (int y = 0; y < 480; y += 61)
    for (int x = 0; x < 752; x += 89) EXPECT_EQ(f0.image(x, y), grey.at<uint8_t>(y, x));
  ASSERT_TRUE(d.frames->Next(&f));
  EXPECT_NEAR(f.t_s - f0.t_s, 0.050000128, 1e-6);  // 1403715273312143104 - ...262142976 ns
  int64_t n = 2;
  while (d.frames->Next(&f)) ++n;
  EXPECT_EQ(n, 95);
  EXPECT_EQ(f.index, 94);
}

}  // namespace
}  // namespace rsslam
