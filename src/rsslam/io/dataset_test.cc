// OpenDataset on small folders written here: one per layout, and the bad inputs frame_source.h
// and dataset.h promise to reject (at open or at read).
#include "rsslam/io/dataset.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "rsslam/image/image_io.h"
#include "rsslam/util/error.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A grey image whose pixels encode the frame: value(x, y) = (base + x + 2 y) mod 256.
ImageF Pattern(int w, int h, int base) {
  ImageF img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img(x, y) = static_cast<float>((base + x + 2 * y) % 256);
  return img;
}

void WriteText(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

void WritePattern(const fs::path& p, int base, int w = 16, int h = 12) {
  fs::create_directories(p.parent_path());
  SaveImagePng8(Pattern(w, h, base), p.string());
}

std::vector<DatasetFrame> ReadAll(FrameSource& src) {
  std::vector<DatasetFrame> frames;
  DatasetFrame f;
  while (src.Next(&f)) frames.push_back(f);
  return frames;
}

// Runs `fn`, expects an InputError whose message holds every piece of `parts`.
template <typename Fn>
InputError ExpectInputError(Fn fn, const std::vector<std::string>& parts) {
  try {
    fn();
  } catch (const InputError& e) {
    for (const std::string& p : parts) EXPECT_THAT(e.what(), HasSubstr(p));
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", 0, "");
}

TEST(OpenDataset, ImageFolderSortedByNameTimedByFrameRate) {
  const fs::path dir = testing::ScratchDir("ds_plain");
  // Written out of order: the reader must sort by name.
  WritePattern(dir / "frame_002.png", 20);
  WritePattern(dir / "frame_000.png", 0);
  WritePattern(dir / "frame_001.png", 10);
  WriteText(dir / "notes.md", "not an image");
  WriteText(dir / "._frame_000.png", "a macOS resource fork, not an image");
  DatasetOptions opt;
  opt.frame_rate_hz = 25.0;
  Dataset d = OpenDataset(dir.string(), opt);
  EXPECT_EQ(d.layout, DatasetLayout::kImageFolder);
  EXPECT_EQ(d.frames->frame_count(), 3);
  const auto frames = ReadAll(*d.frames);
  ASSERT_EQ(frames.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(frames[i].index, i);
    EXPECT_DOUBLE_EQ(frames[i].t_s, i / 25.0);
    EXPECT_EQ(fs::path(frames[i].path).filename(), "frame_00" + std::to_string(i) + ".png");
    EXPECT_EQ(frames[i].image.width(), 16);
    EXPECT_EQ(frames[i].image(3, 2), static_cast<float>(10 * i + 3 + 4));
  }
  EXPECT_TRUE(d.calibration_path.empty());
  EXPECT_TRUE(d.ground_truth_path.empty());
}

TEST(OpenDataset, ImageFolderWithPlainTimesTxt) {
  const fs::path dir = testing::ScratchDir("ds_plain_times");
  for (int i = 0; i < 3; ++i)
    WritePattern(dir / "images" / ("img" + std::to_string(i) + ".png"), i);
  WriteText(dir / "times.txt", "1.000\n1.040\n1.080\n");
  Dataset d = OpenDataset(dir.string());
  EXPECT_EQ(d.layout, DatasetLayout::kImageFolder);
  const auto frames = ReadAll(*d.frames);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_DOUBLE_EQ(frames[2].t_s, 1.08);
  EXPECT_EQ(fs::path(frames[2].path).filename(), "img2.png");
  EXPECT_NEAR(d.frames->median_frame_interval_s(), 0.04, 1e-12);
  // The camera's interval, from the whole listing: a stride does not lengthen it.
  DatasetOptions stride;
  stride.selection.stride = 2;
  EXPECT_NEAR(OpenDataset(dir.string(), stride).frames->median_frame_interval_s(), 0.04, 1e-12);
}

TEST(MedianInterval, IsTheMedianOfConsecutiveDifferences) {
  EXPECT_EQ(MedianInterval({}), 0.0);
  EXPECT_EQ(MedianInterval({1.0}), 0.0);
  EXPECT_DOUBLE_EQ(MedianInterval({0.0, 0.1, 0.2, 0.5}), 0.1);    // 0.1, 0.1, 0.3
  EXPECT_DOUBLE_EQ(MedianInterval({0.0, 1.0, 3.0, 6.0, 7.0}), 1.5);  // 1, 2, 3, 1
}

TEST(OpenDataset, ImageFolderErrors) {
  const fs::path dir = testing::ScratchDir("ds_plain_errors");
  ExpectInputError([&] { OpenDataset((dir / "absent").string()); }, {"absent", "does not exist"});
  ExpectInputError([&] { OpenDataset(dir.string()); },
                   {dir.string(), "expected image files, found none"});
  WritePattern(dir / "a.png", 0);
  WritePattern(dir / "b.png", 1);
  ExpectInputError([&] { OpenDataset(dir.string()); }, {"give a frame rate"});
  // Fewer timestamps than images, then more.
  WriteText(dir / "times.txt", "0.1\n");
  ExpectInputError([&] { OpenDataset(dir.string()); }, {"times.txt", "1 timestamps for 2 images"});
  WriteText(dir / "times.txt", "0.1\n0.2\n0.3\n");
  InputError e = ExpectInputError([&] { OpenDataset(dir.string()); },
                                  {"times.txt:3: ", "3 timestamps for 2 images"});
  EXPECT_EQ(e.line(), 3);
  DatasetOptions opt;
  opt.allow_missing_tail = true;
  EXPECT_EQ(OpenDataset(dir.string(), opt).frames->frame_count(), 2);
  WriteText(dir / "times.txt", "0.1\n0.1\n");
  ExpectInputError([&] { OpenDataset(dir.string()); }, {"times.txt:2: ", "duplicated"});
}

TEST(OpenDataset, SimulatorFolder) {
  const fs::path dir = testing::ScratchDir("ds_sim");
  for (int i = 0; i < 4; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", i);
    WritePattern(dir / "images" / name, 40 * i);
  }
  WriteText(dir / "times.txt", "0 0.000\n1 0.050\n2 0.100\n3 0.150\n");
  WriteText(dir / "camera.yaml", "camera: {}\n");
  WriteText(dir / "groundtruth.txt", "0 0 0 0 0 0 0 1\n");
  DatasetOptions opt;
  opt.selection.start_index = 1;
  opt.selection.stride = 2;
  Dataset d = OpenDataset(dir.string(), opt);
  EXPECT_EQ(d.layout, DatasetLayout::kSimulator);
  EXPECT_EQ(d.listed_frames, 4);
  EXPECT_EQ(fs::path(d.calibration_path), dir / "camera.yaml");
  EXPECT_EQ(d.calibration_kind, CalibrationKind::kProjectYaml);
  EXPECT_EQ(fs::path(d.ground_truth_path), dir / "groundtruth.txt");
  EXPECT_EQ(d.ground_truth_kind, GroundTruthKind::kTumCamera);
  EXPECT_EQ(d.frames->frame_count(), 2);
  const auto frames = ReadAll(*d.frames);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].source_index, 1);
  EXPECT_EQ(frames[1].source_index, 3);
  EXPECT_EQ(frames[1].index, 1);
  EXPECT_DOUBLE_EQ(frames[1].t_s, 0.15);
  EXPECT_EQ(fs::path(frames[1].path).filename(), "000003.png");
  EXPECT_EQ(frames[1].image(0, 0), 120.0f);
}

TEST(OpenDataset, TumMonoVoFolderWithExposures) {
  const fs::path dir = testing::ScratchDir("ds_monovo");
  for (int i = 0; i < 3; ++i)
    WritePattern(dir / "images" / ("0000" + std::to_string(i) + ".jpg"), i);
  WriteText(dir / "times.txt", "00000 1.000000 10.0\n00001 1.033333 12.0\n00002 1.066667 14.0\n");
  WriteText(dir / "camera.txt", "0.5 0.5 0.5 0.5 0\n640 480\ncrop\n640 480\n");
  Dataset d = OpenDataset(dir.string());
  EXPECT_EQ(d.layout, DatasetLayout::kTumMonoVO);
  EXPECT_EQ(d.calibration_kind, CalibrationKind::kCameraTxt);
  EXPECT_EQ(fs::path(d.calibration_path), dir / "camera.txt");
  const auto frames = ReadAll(*d.frames);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_DOUBLE_EQ(frames[1].exposure_ms, 12.0);
  EXPECT_DOUBLE_EQ(frames[2].t_s, 1.066667);
}

TEST(OpenDataset, TumMonoVoErrors) {
  const fs::path dir = testing::ScratchDir("ds_monovo_errors");
  WriteText(dir / "times.txt", "00000 1.0 10.0\n");
  WriteText(dir / "camera.txt", "0.5 0.5 0.5 0.5 0\n");
  WriteText(dir / "images.zip", "PK");
  ExpectInputError([&] { OpenDataset(dir.string()); }, {"images.zip", "not supported", "unzip"});
  fs::remove(dir / "images.zip");
  WritePattern(dir / "images" / "00000.png", 0);
  WritePattern(dir / "images" / "00001.png", 1);
  WriteText(dir / "times.txt", "00000 1.0 10.0\n00007 1.1 10.0\n00001 1.2 10.0\n");
  InputError e = ExpectInputError([&] { OpenDataset(dir.string()); },
                                  {"times.txt:2: ", "00007", "does not exist", "a gap"});
  EXPECT_EQ(e.line(), 2);
  WriteText(dir / "times.txt", "00000 1.0 10.0\n00001 1.1 nan\n");
  ExpectInputError([&] { OpenDataset(dir.string()); }, {"times.txt:2: ", "finite"});
  WritePattern(dir / "images" / "00001.jpg", 1);
  WriteText(dir / "times.txt", "00000 1.0 10.0\n00001 1.1 10.0\n");
  ExpectInputError([&] { OpenDataset(dir.string()); },
                   {"times.txt:2: ", "'00001' is ambiguous", "00001.jpg", "00001.png"});
  // A full file name also names an image; two names reaching one file are rejected.
  WriteText(dir / "times.txt", "00000.png 1.0\n00001.jpg 1.1\n");
  Dataset d = OpenDataset(dir.string());
  DatasetFrame f;
  ASSERT_TRUE(d.frames->Next(&f));
  ASSERT_TRUE(d.frames->Next(&f));
  EXPECT_EQ(fs::path(f.path).filename(), "00001.jpg");
  WriteText(dir / "times.txt", "00000 1.0\n0 1.1\n");
  ExpectInputError([&] { OpenDataset(dir.string()); },
                   {"times.txt:2: ", "already listed at line 1"});
}

TEST(OpenDataset, TumRgbdFolderConvertsColourToGrey) {
  const fs::path dir = testing::ScratchDir("ds_rgbd");
  fs::create_directories(dir / "rgb");
  // A colour image (B, G, R) = (10, 100, 200): grey = 0.114 B + 0.587 G + 0.299 R.
  cv::Mat colour(12, 16, CV_8UC3, cv::Scalar(10, 100, 200));
  ASSERT_TRUE(cv::imwrite((dir / "rgb" / "1.000000.png").string(), colour));
  WritePattern(dir / "rgb" / "1.033000.png", 5);
  WriteText(dir / "rgb.txt",
            "# color images\n# timestamp filename\n1.000000 rgb/1.000000.png\n"
            "1.033000 rgb/1.033000.png\n");
  WriteText(dir / "groundtruth.txt", "# ground truth\n");
  Dataset d = OpenDataset(dir.string());
  EXPECT_EQ(d.layout, DatasetLayout::kTumRgbd);
  EXPECT_EQ(d.ground_truth_kind, GroundTruthKind::kTumCamera);
  EXPECT_EQ(d.calibration_kind, CalibrationKind::kNone);
  const auto frames = ReadAll(*d.frames);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].channels, 3);
  EXPECT_NEAR(frames[0].image(4, 4), 0.114 * 10 + 0.587 * 100 + 0.299 * 200, 0.6);
  EXPECT_DOUBLE_EQ(frames[1].t_s, 1.033);
  EXPECT_EQ(frames[1].channels, 1);
  // The listing file given directly opens its folder.
  EXPECT_EQ(OpenDataset((dir / "rgb.txt").string()).layout, DatasetLayout::kTumRgbd);
}

TEST(OpenDataset, MissingListedImagesAndTruncatedListings) {
  const fs::path dir = testing::ScratchDir("ds_rgbd_missing");
  WritePattern(dir / "rgb" / "a.png", 0);
  WritePattern(dir / "rgb" / "b.png", 1);
  const std::string head = "# timestamp filename\n1.0 rgb/a.png\n2.0 rgb/b.png\n";
  WriteText(dir / "rgb.txt", head + "3.0 rgb/c.png\n4.0 rgb/d.png\n");
  InputError e =
      ExpectInputError([&] { OpenDataset(dir.string()); },
                       {"rgb.txt:4: ", "rgb/c.png does not exist", "--allow-missing-tail"});
  EXPECT_EQ(e.line(), 4);
  DatasetOptions opt;
  opt.allow_missing_tail = true;
  Dataset d = OpenDataset(dir.string(), opt);
  EXPECT_EQ(d.listed_frames, 2);
  EXPECT_EQ(ReadAll(*d.frames).size(), 2u);
  // A gap in the middle is an error even when a missing tail is allowed.
  WriteText(dir / "rgb.txt", "1.0 rgb/a.png\n1.5 rgb/gap.png\n2.0 rgb/b.png\n");
  e = ExpectInputError([&] { OpenDataset(dir.string(), opt); },
                       {"rgb.txt:2: ", "gap.png", "a gap"});
  // Nothing present at all.
  WriteText(dir / "rgb.txt", "1.0 rgb/x.png\n");
  ExpectInputError([&] { OpenDataset(dir.string(), opt); }, {"rgb.txt:1: ", "does not exist"});
  WriteText(dir / "rgb.txt", "# only comments\n");
  ExpectInputError([&] { OpenDataset(dir.string()); }, {"rgb.txt", "found none"});
}

TEST(OpenDataset, AslFolder) {
  const fs::path dir = testing::ScratchDir("ds_asl");
  const fs::path cam = dir / "mav0" / "cam0";
  const int64_t t0 = 1403715273262142976LL;
  std::string csv = "#timestamp [ns],filename\n";
  for (int i = 0; i < 3; ++i) {
    const std::string name = std::to_string(t0 + i * 50000000LL) + ".png";
    WritePattern(cam / "data" / name, 7 * i);
    csv += std::to_string(t0 + i * 50000000LL) + "," + name + "\n";
  }
  WriteText(cam / "data.csv", csv);
  WriteText(cam / "sensor.yaml", "sensor_type: camera\n");
  WriteText(dir / "mav0" / "state_groundtruth_estimate0" / "data.csv", "#timestamp\n");
  Dataset d = OpenDataset(dir.string());
  EXPECT_EQ(d.layout, DatasetLayout::kAsl);
  EXPECT_EQ(fs::path(d.sensor_yaml_path), cam / "sensor.yaml");
  EXPECT_EQ(d.calibration_kind, CalibrationKind::kAslSensorYaml);
  EXPECT_EQ(d.ground_truth_kind, GroundTruthKind::kAslBody);
  EXPECT_EQ(fs::path(d.ground_truth_path),
            dir / "mav0" / "state_groundtruth_estimate0" / "data.csv");
  const auto frames = ReadAll(*d.frames);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_NEAR(frames[0].t_s, 1403715273.262142976, 1e-6);
  EXPECT_NEAR(frames[2].t_s - frames[0].t_s, 0.1, 1e-6);
  EXPECT_EQ(frames[2].image(0, 0), 14.0f);
  // mav0/ and cam0/ given directly; a Kalibr camchain beats sensor.yaml.
  WriteText(dir / "camchain-imucam.yaml", "cam0: {}\n");
  Dataset d2 = OpenDataset((dir / "mav0").string() + "/");
  EXPECT_EQ(d2.layout, DatasetLayout::kAsl);
  EXPECT_EQ(d2.calibration_kind, CalibrationKind::kKalibrCamchain);
  EXPECT_EQ(fs::path(d2.calibration_path), dir / "camchain-imucam.yaml");
  EXPECT_EQ(OpenDataset(cam.string()).frames->frame_count(), 3);
  // Another camera that is not there.
  DatasetOptions opt;
  opt.asl_camera = 1;
  ExpectInputError([&] { OpenDataset(dir.string(), opt); }, {"cam1", "data.csv"});
  // A listed image that is missing.
  WriteText(cam / "data.csv", csv + std::to_string(t0 + 150000000LL) + ",nope.png\n");
  InputError e = ExpectInputError([&] { OpenDataset(dir.string()); }, {"data.csv:5: ", "nope.png"});
  EXPECT_EQ(e.line(), 5);
}

TEST(FrameSource, SizeChangeMidSequenceIsAnErrorWhenThatFrameIsRead) {
  const fs::path dir = testing::ScratchDir("ds_size_change");
  WritePattern(dir / "0.png", 0);
  WritePattern(dir / "1.png", 1);
  WritePattern(dir / "2.png", 2, 20, 12);
  DatasetOptions opt;
  opt.frame_rate_hz = 10;
  Dataset d = OpenDataset(dir.string(), opt);
  DatasetFrame f;
  ASSERT_TRUE(d.frames->Next(&f));
  ASSERT_TRUE(d.frames->Next(&f));
  ExpectInputError([&] { d.frames->Next(&f); },
                   {(dir / "2.png").string(), "16x12", "20x12", (dir / "0.png").string()});
}

TEST(FrameSource, TruncatedAndEmptyImagesAreErrorsAtRead) {
  const fs::path dir = testing::ScratchDir("ds_truncated");
  WritePattern(dir / "0.png", 0, 64, 48);
  WritePattern(dir / "1.png", 1, 64, 48);
  WriteText(dir / "2.png", "");
  const auto size = fs::file_size(dir / "1.png");
  fs::resize_file(dir / "1.png", size / 2);
  DatasetOptions opt;
  opt.frame_rate_hz = 10;
  Dataset d = OpenDataset(dir.string(), opt);
  DatasetFrame f;
  ASSERT_TRUE(d.frames->Next(&f));
  ExpectInputError([&] { d.frames->Next(&f); }, {(dir / "1.png").string(), "cannot decode"});
  opt.selection.start_index = 2;
  Dataset d2 = OpenDataset(dir.string(), opt);
  ExpectInputError([&] { d2.frames->Next(&f); }, {(dir / "2.png").string(), "cannot decode"});
  // Listed images: the error names the listing line too.
  WriteText(dir / "rgb.txt", "0.0 0.png\n0.1 1.png\n");
  Dataset d3 = OpenDataset(dir.string());
  ASSERT_TRUE(d3.frames->Next(&f));
  ExpectInputError([&] { d3.frames->Next(&f); },
                   {(dir / "1.png").string() + ": cannot decode",
                    "(listed at " + (dir / "rgb.txt").string() + ":2)"});
}

TEST(FrameSource, SixteenBitImageAmongEightBitIsScaled) {
  const fs::path dir = testing::ScratchDir("ds_16bit");
  WritePattern(dir / "0.png", 0);
  cv::Mat m16(12, 16, CV_16UC1, cv::Scalar(65535 / 5));
  ASSERT_TRUE(cv::imwrite((dir / "1.png").string(), m16));
  DatasetOptions opt;
  opt.frame_rate_hz = 10;
  Dataset d = OpenDataset(dir.string(), opt);
  const auto frames = ReadAll(*d.frames);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].bit_depth, 8);
  EXPECT_EQ(frames[1].bit_depth, 16);
  EXPECT_NEAR(frames[1].image(5, 5), 51.0, 0.01);
}

TEST(FrameSource, SelectionOptions) {
  const fs::path dir = testing::ScratchDir("ds_selection");
  for (int i = 0; i < 7; ++i) WritePattern(dir / (std::to_string(i) + ".png"), i);
  DatasetOptions opt;
  opt.frame_rate_hz = 1;
  opt.selection.start_index = 2;
  opt.selection.stride = 2;
  opt.selection.max_frames = 2;
  Dataset d = OpenDataset(dir.string(), opt);
  EXPECT_EQ(d.frames->frame_count(), 2);
  const auto frames = ReadAll(*d.frames);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].source_index, 2);
  EXPECT_EQ(frames[1].source_index, 4);
  EXPECT_DOUBLE_EQ(frames[1].t_s, 4.0);
  opt.selection.max_frames = -1;
  EXPECT_EQ(OpenDataset(dir.string(), opt).frames->frame_count(), 3);  // 2, 4, 6
  opt.selection.start_index = 7;
  ExpectInputError([&] { OpenDataset(dir.string(), opt); }, {"start index 7", "7 frames"});
  opt.selection.start_index = 0;
  opt.selection.stride = 0;
  ExpectInputError([&] { OpenDataset(dir.string(), opt); }, {"stride"});
  opt.selection.stride = 1;
  opt.selection.max_frames = 0;
  ExpectInputError([&] { OpenDataset(dir.string(), opt); }, {"max frames"});
  opt.selection.max_frames = -1;
  opt.frame_rate_hz = std::nan("");
  ExpectInputError([&] { OpenDataset(dir.string(), opt); }, {"frame rate"});
}

TEST(OpenDataset, VideoFileTimedByContainerFps) {
  const fs::path dir = testing::ScratchDir("ds_video");
  const fs::path video = dir / "clip.avi";
  {
    cv::VideoWriter writer(video.string(), cv::CAP_OPENCV_MJPEG,
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48),
                           /*isColor=*/true);
    ASSERT_TRUE(writer.isOpened()) << "OpenCV's built-in MJPEG writer is unavailable";
    for (int i = 0; i < 5; ++i)
      writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(40 * i + 20)));
  }
  DatasetOptions opt;
  opt.selection.start_index = 1;
  Dataset d = OpenDataset(video.string(), opt);
  EXPECT_EQ(d.layout, DatasetLayout::kVideo);
  EXPECT_EQ(d.frames->frame_count(), 4);
  const auto frames = ReadAll(*d.frames);
  ASSERT_EQ(frames.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(frames[i].source_index, i + 1);
    EXPECT_DOUBLE_EQ(frames[i].t_s, (i + 1) / 10.0);
    EXPECT_EQ(frames[i].image.width(), 64);
    EXPECT_NEAR(frames[i].image(32, 24), 40 * (i + 1) + 20, 3.0);  // JPEG is lossy
  }
  EXPECT_DOUBLE_EQ(d.frames->median_frame_interval_s(), 0.1);
  WriteText(dir / "not_a_video.avi", "garbage bytes, not a container");
  ExpectInputError([&] { OpenDataset((dir / "not_a_video.avi").string()); },
                   {"not_a_video.avi", "cannot open"});
}

// A five-frame MJPEG clip at 10 Hz in `dir`.
fs::path WriteClip(const fs::path& dir) {
  const fs::path video = dir / "clip.avi";
  cv::VideoWriter writer(video.string(), cv::CAP_OPENCV_MJPEG,
                         cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(64, 48),
                         /*isColor=*/true);
  EXPECT_TRUE(writer.isOpened()) << "OpenCV's built-in MJPEG writer is unavailable";
  for (int i = 0; i < 5; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(40 * i + 20)));
  return video;
}

// A frame rate given for a video replaces the container's; a timestamps file gives each frame
// its own time (a phone's variable frame rate) and the frame interval is their median.
TEST(OpenDataset, VideoTimedByAFrameRateOrATimestampsFile) {
  const fs::path dir = testing::ScratchDir("ds_video_timing");
  const fs::path video = WriteClip(dir);
  DatasetOptions fps;
  fps.frame_rate_hz = 30.0;
  Dataset d = OpenDataset(video.string(), fps);
  auto frames = ReadAll(*d.frames);
  ASSERT_EQ(frames.size(), 5u);
  EXPECT_DOUBLE_EQ(frames[3].t_s, 3 / 30.0);
  EXPECT_DOUBLE_EQ(d.frames->median_frame_interval_s(), 1 / 30.0);

  const std::vector<double> stamps = {100.0, 100.034, 100.066, 100.101, 100.133};
  WriteText(dir / "stamps.txt", "# t_s\n100.0\n100.034\n100.066\n100.101\n100.133\n");
  DatasetOptions ts;
  ts.video_timestamps_path = (dir / "stamps.txt").string();
  ts.selection.start_index = 1;
  d = OpenDataset(video.string(), ts);
  frames = ReadAll(*d.frames);
  ASSERT_EQ(frames.size(), 4u);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(frames[i].t_s, stamps[i + 1]);
  EXPECT_NEAR(d.frames->median_frame_interval_s(), 0.0330, 1e-9);  // of 34, 32, 35, 32 ms
  // The indexed layout, as the simulator's times.txt.
  WriteText(dir / "indexed.txt", "0 5.0\n1 5.1\n2 5.2\n3 5.3\n4 5.4\n");
  ts.video_timestamps_path = (dir / "indexed.txt").string();
  d = OpenDataset(video.string(), ts);
  ASSERT_EQ(ReadAll(*d.frames).back().t_s, 5.4);

  WriteText(dir / "skips.txt", "0 5.0\n2 5.1\n");
  ts.video_timestamps_path = (dir / "skips.txt").string();
  ExpectInputError([&] { OpenDataset(video.string(), ts); },
                   {"skips.txt:2: ", "expected frame index 1"});
  WriteText(dir / "short.txt", "1.0\n1.1\n1.2\n");
  ts.video_timestamps_path = (dir / "short.txt").string();
  ts.selection.start_index = 0;
  d = OpenDataset(video.string(), ts);
  ExpectInputError([&] { ReadAll(*d.frames); }, {"short.txt", "lists 3 timestamps", "frame 3"});
  ExpectInputError([&] { OpenDataset(dir.string(), ts); }, {"for video input"});
  ts.frame_rate_hz = 30.0;
  ExpectInputError([&] { OpenDataset(video.string(), ts); }, {"not both"});
}

}  // namespace
}  // namespace rsslam
