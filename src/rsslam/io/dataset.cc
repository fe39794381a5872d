#include "rsslam/io/dataset.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "rsslam/io/dataset_lists.h"
#include "rsslam/util/error.h"
#include "rsslam/util/text.h"

namespace rsslam {
namespace fs = std::filesystem;

const char* DatasetLayoutName(DatasetLayout layout) {
  switch (layout) {
    case DatasetLayout::kAuto:
      return "auto";
    case DatasetLayout::kImageFolder:
      return "image folder";
    case DatasetLayout::kTumMonoVO:
      return "TUM monoVO";
    case DatasetLayout::kSimulator:
      return "rsslam simulator";
    case DatasetLayout::kTumRgbd:
      return "TUM RGB-D";
    case DatasetLayout::kAsl:
      return "ASL (EuRoC / TUM RS-VI)";
    case DatasetLayout::kVideo:
      return "video";
  }
  return "unknown";
}

void DatasetOptions::Check() const {
  selection.Check();
  if (!std::isfinite(frame_rate_hz) || frame_rate_hz < 0) {
    throw InputError(
        "", 0, "expected a frame rate >= 0 Hz (0 = none), found " + std::to_string(frame_rate_hz));
  }
  if (asl_camera < 0) {
    throw InputError("", 0,
                     "expected an ASL camera number >= 0, found " + std::to_string(asl_camera));
  }
}

namespace {

bool IsFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}
bool IsDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool HasImageExtension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const char* const kExtensions[] = {".png", ".jpg", ".jpeg", ".pgm", ".ppm",
                                            ".pnm", ".bmp", ".tif",  ".tiff"};
  for (const char* e : kExtensions) {
    if (ext == e) return true;
  }
  return false;
}

// Image files directly in `dir`, sorted by file name.
std::vector<fs::path> ListImages(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    // Names starting with '.' are hidden files, e.g. the "._name.png" resource forks macOS
    // leaves beside every image it copies: never frames.
    const std::string name = it->path().filename().string();
    if (!name.empty() && name[0] != '.' && IsFile(it->path()) && HasImageExtension(it->path())) {
      out.push_back(it->path());
    }
  }
  if (ec) throw InputError(dir.string(), 0, "cannot list the folder: " + ec.message());
  std::sort(out.begin(), out.end(),
            [](const fs::path& a, const fs::path& b) { return a.filename() < b.filename(); });
  return out;
}

std::ifstream OpenListing(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw InputError(p.string(), 0, "cannot open file for reading");
  return in;
}

// Every listed image must exist (checked now, so a run does not stop half-way). With
// `allow_missing_tail`, a listing that runs past the images present is cut before its first
// missing image, provided no later listed image exists.
void CheckListedImagesExist(std::vector<ListedImage>* images, bool allow_missing_tail) {
  size_t first_missing = 0;
  while (first_missing < images->size() && IsFile((*images)[first_missing].path)) ++first_missing;
  if (first_missing == images->size()) return;
  const ListedImage& missing = (*images)[first_missing];
  size_t later_present = first_missing + 1;
  while (later_present < images->size() && !IsFile((*images)[later_present].path)) ++later_present;
  const bool is_tail = later_present == images->size();
  std::string what = "listed image " + missing.path + " does not exist";
  if (is_tail && allow_missing_tail && first_missing > 0) {
    images->resize(first_missing);
    return;
  }
  if (is_tail && first_missing > 0) {
    what += " (nor does any later listed image: set the allow_missing_tail option to use the " +
            std::to_string(first_missing) + " frames before it)";
  } else if (!is_tail) {
    what += " (a gap: " + (*images)[later_present].path + " listed at line " +
            std::to_string((*images)[later_present].listing_line) + " exists)";
  }
  throw InputError(missing.listing_file, missing.listing_line, what);
}

// Frames timed by the frame rate, for an image folder without times.txt.
std::vector<ListedImage> ListingAtRate(const std::vector<fs::path>& files,
                                       const fs::path& image_dir, const DatasetOptions& options) {
  if (options.frame_rate_hz <= 0) {
    throw InputError(image_dir.string(), 0,
                     "no times.txt beside the images: give a frame rate to time the frames");
  }
  std::vector<ListedImage> out;
  for (size_t i = 0; i < files.size(); ++i) {
    ListedImage li;
    li.path = files[i].string();
    li.t_s = static_cast<double>(i) / options.frame_rate_hz;
    out.push_back(std::move(li));
  }
  return out;
}

// A times.txt without names pairs its lines with the images in order: one per image (with
// allow_missing_tail, lines past the last image are dropped).
void MatchCountByPosition(size_t n_files, const fs::path& image_dir, const std::string& times_file,
                          const DatasetOptions& options, std::vector<TimesTxtEntry>* entries) {
  if (entries->size() == n_files) return;
  const std::string counts = std::to_string(entries->size()) + " timestamps for " +
                             std::to_string(n_files) + " images in " + image_dir.string();
  if (entries->size() < n_files) {
    throw InputError(times_file, 0, "expected one timestamp per image, found " + counts);
  }
  if (!options.allow_missing_tail) {
    throw InputError(times_file, (*entries)[n_files].line,
                     "expected one timestamp per image, found " + counts +
                         " (set the allow_missing_tail option to use the first " +
                         std::to_string(n_files) + ")");
  }
  entries->resize(n_files);
}

bool IsShortNumber(const std::string& s) {
  return !s.empty() && s.size() < 18 &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// Images by file name, by stem, and by the integer value of a numeric stem ("7" finds
// 000007.png). Two files with one stem (a.png, a.jpg) make a name in times.txt ambiguous.
class ImageNames {
 public:
  explicit ImageNames(const std::vector<fs::path>& files) {
    for (const fs::path& f : files) {
      by_name_.emplace(f.filename().string(), f);
      const std::string stem = f.stem().string();
      if (!by_stem_.emplace(stem, f).second) ambiguous_.emplace(stem, f);
      if (IsShortNumber(stem)) by_number_.emplace(std::stoll(stem), f);
    }
  }

  // The image a times.txt name refers to (a path that does not exist when none does).
  std::string Find(const std::string& id, const fs::path& image_dir, const std::string& times_file,
                   int line) const {
    if (auto n = by_name_.find(id); n != by_name_.end()) {
      return n->second.string();  // the name with its extension ("000000.png")
    }
    if (auto it = by_stem_.find(id); it != by_stem_.end()) {
      if (auto a = ambiguous_.find(id); a != ambiguous_.end()) {
        throw InputError(times_file, line,
                         "image name '" + id + "' is ambiguous: both " + it->second.string() +
                             " and " + a->second.string() + " exist");
      }
      return it->second.string();
    }
    std::optional<fs::path> found;
    if (IsShortNumber(id)) {
      if (auto jt = by_number_.find(std::stoll(id)); jt != by_number_.end()) found = jt->second;
    }
    return found ? found->string() : (image_dir / (id + ".<image>")).string();
  }

 private:
  std::map<std::string, fs::path> by_stem_, ambiguous_, by_name_;
  std::map<long long, fs::path> by_number_;
};

// Images of an image folder, matched to times.txt when there is one.
std::vector<ListedImage> ImageFolderListing(const fs::path& image_dir,
                                            const std::optional<fs::path>& times_txt,
                                            const DatasetOptions& options) {
  const std::vector<fs::path> files = ListImages(image_dir);
  if (files.empty()) throw InputError(image_dir.string(), 0, "expected image files, found none");
  if (!times_txt) return ListingAtRate(files, image_dir, options);

  const std::string times_file = times_txt->string();
  std::ifstream in = OpenListing(*times_txt);
  std::vector<TimesTxtEntry> entries = ParseTimesTxt(in, times_file);
  if (entries.empty())
    throw InputError(times_file, 0, "expected at least one timestamp, found none");
  const bool by_position = entries.front().id.empty();
  if (by_position) MatchCountByPosition(files.size(), image_dir, times_file, options, &entries);

  const ImageNames names(files);
  std::map<std::string, int> used_by_line;
  std::vector<ListedImage> out;
  for (size_t i = 0; i < entries.size(); ++i) {
    const TimesTxtEntry& e = entries[i];
    ListedImage li;
    li.t_s = e.t_s;
    li.exposure_ms = e.exposure_ms;
    li.listing_file = times_file;
    li.listing_line = e.line;
    li.path = by_position ? files[i].string() : names.Find(e.id, image_dir, times_file, e.line);
    // Different names can reach one file ("7" and "007"): it would be two frames at two times.
    if (auto [u, inserted] = used_by_line.emplace(li.path, e.line); !inserted) {
      throw InputError(
          times_file, e.line,
          "image " + li.path + " is already listed at line " + std::to_string(u->second));
    }
    out.push_back(std::move(li));
  }
  CheckListedImagesExist(&out, options.allow_missing_tail);
  return out;
}

std::vector<ListedImage> TumRgbdListing(const fs::path& root, const DatasetOptions& options) {
  const fs::path rgb_txt = root / "rgb.txt";
  std::ifstream in = OpenListing(rgb_txt);
  const std::vector<RgbTxtEntry> entries = ParseRgbTxt(in, rgb_txt.string());
  if (entries.empty())
    throw InputError(rgb_txt.string(), 0, "expected at least one image, found none");
  std::vector<ListedImage> out;
  for (const RgbTxtEntry& e : entries) {
    ListedImage li;
    li.path = (root / e.relative_path).string();
    li.t_s = e.t_s;
    li.listing_file = rgb_txt.string();
    li.listing_line = e.line;
    out.push_back(std::move(li));
  }
  CheckListedImagesExist(&out, options.allow_missing_tail);
  return out;
}

std::vector<ListedImage> AslListing(const fs::path& cam_dir, const DatasetOptions& options) {
  const fs::path csv = cam_dir / "data.csv";
  std::ifstream in = OpenListing(csv);
  const std::vector<AslCsvEntry> entries = ParseAslCameraCsv(in, csv.string());
  if (entries.empty()) throw InputError(csv.string(), 0, "expected at least one image, found none");
  std::vector<ListedImage> out;
  for (const AslCsvEntry& e : entries) {
    ListedImage li;
    li.path = (cam_dir / "data" / e.filename).string();
    li.t_s = e.t_s;
    li.listing_file = csv.string();
    li.listing_line = e.line;
    out.push_back(std::move(li));
  }
  CheckListedImagesExist(&out, options.allow_missing_tail);
  return out;
}

// Kalibr camchain files are named freely ("camchain.yaml", "camchain-imucam-....yaml").
std::optional<fs::path> FindCamchain(const fs::path& dir) {
  if (!IsDir(dir)) return std::nullopt;
  std::vector<fs::path> found;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::string ext = it->path().extension().string();
    if (IsFile(it->path()) && name.find("camchain") != std::string::npos &&
        (ext == ".yaml" || ext == ".yml")) {
      found.push_back(it->path());
    }
  }
  if (found.empty()) return std::nullopt;
  std::sort(found.begin(), found.end());
  return found.front();
}

void SetCalibration(Dataset* d, const fs::path& p, CalibrationKind kind) {
  d->calibration_path = p.string();
  d->calibration_kind = kind;
}

// camera.yaml (project), camera.txt, camchain in the folder, in that order of preference.
void FindFolderCalibration(const fs::path& root, Dataset* d) {
  if (IsFile(root / "camera.yaml")) {
    SetCalibration(d, root / "camera.yaml", CalibrationKind::kProjectYaml);
  } else if (IsFile(root / "camera.txt")) {
    SetCalibration(d, root / "camera.txt", CalibrationKind::kCameraTxt);
  } else if (auto c = FindCamchain(root)) {
    SetCalibration(d, *c, CalibrationKind::kKalibrCamchain);
  }
}

void FindTumGroundTruth(const fs::path& root, Dataset* d) {
  if (IsFile(root / "groundtruth.txt")) {
    d->ground_truth_path = (root / "groundtruth.txt").string();
    d->ground_truth_kind = GroundTruthKind::kTumCamera;
  }
}

struct AslPaths {
  fs::path root;  // the folder holding mav0/ (or the camera folder when given directly)
  fs::path mav0;  // empty when a camera folder was given directly
  fs::path cam;
};

std::optional<AslPaths> FindAsl(const fs::path& root, int camera) {
  const std::string cam_name = "cam" + std::to_string(camera);
  if (IsDir(root / "mav0")) return AslPaths{root, root / "mav0", root / "mav0" / cam_name};
  if (IsDir(root / cam_name) && IsFile(root / cam_name / "data.csv")) {
    return AslPaths{root.parent_path(), root, root / cam_name};
  }
  if (IsFile(root / "data.csv") && IsDir(root / "data")) return AslPaths{root, fs::path(), root};
  return std::nullopt;
}

void OpenAsl(const AslPaths& asl, const DatasetOptions& options, Dataset* d) {
  if (!IsFile(asl.cam / "data.csv")) {
    throw InputError((asl.cam / "data.csv").string(), 0,
                     "expected the ASL camera listing (mav0/camN/data.csv), it does not exist");
  }
  std::vector<ListedImage> images = AslListing(asl.cam, options);
  d->listed_frames = static_cast<int64_t>(images.size());
  d->frames = MakeListedFrameSource(std::move(images), options.selection);
  if (IsFile(asl.cam / "sensor.yaml")) d->sensor_yaml_path = (asl.cam / "sensor.yaml").string();
  // A Kalibr camchain (TUM RS-VI ships one, with the line delay) beats EuRoC's sensor.yaml.
  if (auto c = FindCamchain(asl.root)) {
    SetCalibration(d, *c, CalibrationKind::kKalibrCamchain);
  } else if (auto c2 = FindCamchain(asl.root / "dso")) {
    SetCalibration(d, *c2, CalibrationKind::kKalibrCamchain);
  } else if (!d->sensor_yaml_path.empty()) {
    SetCalibration(d, d->sensor_yaml_path, CalibrationKind::kAslSensorYaml);
  }
  if (!asl.mav0.empty()) {
    for (const char* gt : {"state_groundtruth_estimate0", "mocap0"}) {
      const fs::path p = asl.mav0 / gt / "data.csv";
      if (IsFile(p)) {
        d->ground_truth_path = p.string();
        d->ground_truth_kind = GroundTruthKind::kAslBody;
        break;
      }
    }
  }
}

std::optional<fs::path> FindTimesTxt(const fs::path& root, const fs::path& image_dir) {
  if (IsFile(root / "times.txt")) return root / "times.txt";
  if (IsFile(image_dir / "times.txt")) return image_dir / "times.txt";
  return std::nullopt;
}

void OpenImageFolder(const fs::path& root, const DatasetOptions& options, bool need_images_dir,
                     Dataset* d) {
  fs::path image_dir = IsDir(root / "images") ? root / "images" : root;
  if (need_images_dir && image_dir == root) {
    if (IsFile(root / "images.zip")) {
      throw InputError((root / "images.zip").string(), 0,
                       "zipped images are not supported: unzip images.zip into images/");
    }
    throw InputError(root.string(), 0, "expected an images/ folder beside times.txt");
  }
  const std::optional<fs::path> times = FindTimesTxt(root, image_dir);
  std::vector<ListedImage> images = ImageFolderListing(image_dir, times, options);
  d->listed_frames = static_cast<int64_t>(images.size());
  d->frames = MakeListedFrameSource(std::move(images), options.selection);
  FindFolderCalibration(root, d);
  FindTumGroundTruth(root, d);
}

DatasetLayout DetectFolderLayout(const fs::path& root, int asl_camera) {
  if (FindAsl(root, asl_camera)) return DatasetLayout::kAsl;
  if (IsFile(root / "rgb.txt")) return DatasetLayout::kTumRgbd;
  const bool times = IsFile(root / "times.txt");
  if (times && IsFile(root / "camera.txt") &&
      (IsDir(root / "images") || IsFile(root / "images.zip"))) {
    return DatasetLayout::kTumMonoVO;
  }
  if (times && IsFile(root / "camera.yaml") && IsDir(root / "images"))
    return DatasetLayout::kSimulator;
  return DatasetLayout::kImageFolder;
}

}  // namespace

Dataset OpenDataset(const std::string& path_in, const DatasetOptions& options) {
  options.Check();
  fs::path path = fs::path(path_in).lexically_normal();
  if (!path.has_filename() && path.has_parent_path()) path = path.parent_path();  // "seq/"
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path_in, 0, "dataset path does not exist");
  // A listing file given directly stands for its folder.
  if (IsFile(path)) {
    const std::string name = path.filename().string();
    if (name == "rgb.txt" || name == "times.txt" || name == "data.csv") {
      path = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    }
  }

  Dataset d;
  d.root = path.string();
  if (IsFile(path)) {
    if (options.layout != DatasetLayout::kAuto && options.layout != DatasetLayout::kVideo) {
      throw InputError(path_in, 0,
                       std::string("expected a folder for the ") +
                           DatasetLayoutName(options.layout) + " layout, found a file");
    }
    d.layout = DatasetLayout::kVideo;
    d.frames = MakeVideoFrameSource(path.string(), options.selection, options.frame_rate_hz);
    d.listed_frames = -1;
    FindFolderCalibration(path.parent_path().empty() ? fs::path(".") : path.parent_path(), &d);
    return d;
  }
  if (!IsDir(path)) throw InputError(path_in, 0, "expected a folder or a video file");

  d.layout = options.layout == DatasetLayout::kAuto ? DetectFolderLayout(path, options.asl_camera)
                                                    : options.layout;
  switch (d.layout) {
    case DatasetLayout::kAsl: {
      std::optional<AslPaths> asl = FindAsl(path, options.asl_camera);
      if (!asl) {
        throw InputError(path_in, 0, "expected an ASL folder (mav0/camN/data.csv and data/)");
      }
      OpenAsl(*asl, options, &d);
      break;
    }
    case DatasetLayout::kTumRgbd: {
      std::vector<ListedImage> images = TumRgbdListing(path, options);
      d.listed_frames = static_cast<int64_t>(images.size());
      d.frames = MakeListedFrameSource(std::move(images), options.selection);
      FindFolderCalibration(path, &d);
      FindTumGroundTruth(path, &d);
      break;
    }
    case DatasetLayout::kTumMonoVO:
    case DatasetLayout::kSimulator:
      if (!IsFile(path / "times.txt")) {
        throw InputError((path / "times.txt").string(), 0,
                         std::string("expected times.txt for the ") + DatasetLayoutName(d.layout) +
                             " layout, it does not exist");
      }
      OpenImageFolder(path, options, /*need_images_dir=*/true, &d);
      break;
    case DatasetLayout::kImageFolder:
      OpenImageFolder(path, options, /*need_images_dir=*/false, &d);
      break;
    case DatasetLayout::kVideo:
      throw InputError(path_in, 0, "expected a video file, found a folder");
    case DatasetLayout::kAuto:
      RSSLAM_CHECK(false);
  }
  return d;
}

}  // namespace rsslam
