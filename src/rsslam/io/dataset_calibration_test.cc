// Which calibration a dataset gets: its own file, TUM's published intrinsics for a TUM RGB-D
// folder whose name says the camera, or an error listing the files searched.
#include "rsslam/io/dataset_calibration.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "rsslam/image/image_io.h"
#include "rsslam/util/error.h"
#include "support/test_paths.h"

namespace rsslam {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A two-frame TUM RGB-D folder `name` (rgb.txt, depth.txt unless `with_depth` is false).
fs::path WriteTumFolder(const std::string& name, bool with_depth = true) {
  const fs::path dir = testing::ScratchDir("dscal_" + name) / name;
  fs::create_directories(dir / "rgb");
  ImageF img;
  img.Reset(16, 12, 100.0f);
  SaveImagePng8(img, (dir / "rgb" / "1.0.png").string());
  SaveImagePng8(img, (dir / "rgb" / "1.1.png").string());
  std::ofstream(dir / "rgb.txt") << "# timestamp filename\n1.0 rgb/1.0.png\n1.1 rgb/1.1.png\n";
  if (with_depth) std::ofstream(dir / "depth.txt") << "# timestamp filename\n";
  return dir;
}

TEST(TumRgbdFreiburgFromName, ReadsTheCameraFromTheFolderName) {
  EXPECT_EQ(TumRgbdFreiburgFromName("rgbd_dataset_freiburg1_xyz"), 1);
  EXPECT_EQ(TumRgbdFreiburgFromName("rgbd_dataset_freiburg2_desk"), 2);
  EXPECT_EQ(TumRgbdFreiburgFromName("rgbd_dataset_freiburg3_teddy"), 3);
  EXPECT_EQ(TumRgbdFreiburgFromName("tum-fr3-teddy-first200"), 3);
  EXPECT_EQ(TumRgbdFreiburgFromName("FR2_pioneer"), 2);
  EXPECT_EQ(TumRgbdFreiburgFromName("my_sequence"), 0);
  EXPECT_EQ(TumRgbdFreiburgFromName("frame30"), 0);     // "fr" inside a word is no camera
  EXPECT_EQ(TumRgbdFreiburgFromName("fr4_robot"), 0);   // there is no freiburg4 camera
  EXPECT_EQ(TumRgbdFreiburgFromName("freiburg12"), 0);  // nor a freiburg12
}

// fr1 and fr2 images are distorted: the published k1 k2 p1 p2 k3; fr3 is already undistorted.
TEST(ResolveDatasetCalibration, NamedTumFolderGetsThePublishedIntrinsicsWithANote) {
  const fs::path fr1 = WriteTumFolder("rgbd_dataset_freiburg1_xyz");
  const Dataset d1 = OpenDataset(fr1.string());
  EXPECT_EQ(d1.tum_rgbd_freiburg, 1);
  EXPECT_EQ(d1.calibration_kind, CalibrationKind::kTumRgbdPublished);
  const DatasetCalibration c1 = ResolveDatasetCalibration(d1, "");
  const CameraModelSpec& s1 = c1.calibration.input->spec();
  EXPECT_EQ(s1.type, CameraModelType::kRadTan);
  EXPECT_EQ(s1.width, 640);
  EXPECT_EQ(s1.fx, 517.306408);
  EXPECT_EQ(s1.cy, 255.313989);
  EXPECT_EQ(s1.distortion,
            (std::vector<double>{0.262383, -0.953104, -0.005358, 0.002628, 1.163314}));
  EXPECT_EQ(c1.calibration.format, CalibrationFormat::kPublished);
  EXPECT_THAT(c1.note, HasSubstr("freiburg1"));
  EXPECT_THAT(c1.note, HasSubstr("--calib"));
  EXPECT_THAT(c1.source, HasSubstr("published"));

  const Dataset d3 = OpenDataset(WriteTumFolder("tum-fr3-office").string());
  const DatasetCalibration c3 = ResolveDatasetCalibration(d3, "");
  const CameraModelSpec& s3 = c3.calibration.input->spec();
  EXPECT_EQ(s3.type, CameraModelType::kPinhole);
  EXPECT_EQ(s3.fx, 535.4);
  EXPECT_EQ(s3.fy, 539.2);
  EXPECT_EQ(s3.cx, 320.1);
  EXPECT_EQ(s3.cy, 247.6);
}

// A file in the folder, or one the user gives, wins over the published values.
TEST(ResolveDatasetCalibration, AFileWinsOverThePublishedValues) {
  const fs::path dir = WriteTumFolder("rgbd_dataset_freiburg2_desk");
  std::ofstream(dir / "camera.txt") << "500 500 319.5 239.5\n640 480\n";
  const Dataset d = OpenDataset(dir.string());
  EXPECT_EQ(d.calibration_kind, CalibrationKind::kCameraTxt);
  const DatasetCalibration c = ResolveDatasetCalibration(d, "");
  EXPECT_EQ(c.calibration.input->spec().fx, 500.0);
  EXPECT_EQ(c.source, (dir / "camera.txt").string());
  EXPECT_TRUE(c.note.empty());
}

TEST(ResolveDatasetCalibration, NoCalibrationListsTheFilesSearched) {
  // A TUM RGB-D layout whose name does not say the camera: the error gives TUM's values.
  const fs::path tum = WriteTumFolder("my_recording");
  const Dataset d = OpenDataset(tum.string());
  EXPECT_EQ(d.tum_rgbd_freiburg, 0);
  try {
    ResolveDatasetCalibration(d, "");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr((tum / "camera.yaml").string()));
    EXPECT_THAT(e.what(), HasSubstr((tum / "camera.txt").string()));
    EXPECT_THAT(e.what(), HasSubstr("camchain"));
    EXPECT_THAT(e.what(), HasSubstr("--calib"));
    EXPECT_THAT(e.what(), HasSubstr("535.4"));
  }
  // An rgb.txt listing without depth.txt is not a TUM RGB-D recording, whatever its name.
  const Dataset plain = OpenDataset(WriteTumFolder("freiburg3_copy", false).string());
  EXPECT_EQ(plain.tum_rgbd_freiburg, -1);
  EXPECT_EQ(plain.calibration_kind, CalibrationKind::kNone);
  try {
    ResolveDatasetCalibration(plain, "");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("camera.txt"));
    EXPECT_THAT(e.what(), ::testing::Not(HasSubstr("535.4")));
  }
}

// The shared cut-down copy of fr3_teddy: its name says fr3.
TEST(ResolveDatasetCalibration, RealTeddyCopyIsFreiburg3) {
  RSSLAM_REQUIRE_DATA("tum-fr3-teddy-first200");
  DatasetOptions opt;
  opt.allow_missing_tail = true;
  const Dataset d =
      OpenDataset((testing::SharedDataDir() / "tum-fr3-teddy-first200").string(), opt);
  EXPECT_EQ(d.tum_rgbd_freiburg, 3);
  const DatasetCalibration c = ResolveDatasetCalibration(d, "");
  EXPECT_EQ(c.calibration.input->spec().fx, 535.4);
  EXPECT_TRUE(c.calibration.undistortion_is_identity());
}

}  // namespace
}  // namespace rsslam
