#include "rsslam/sim/photos.h"

#include <filesystem>

namespace rsslam::sim {

namespace {

// Debian's python3-skimage installs scikit-image's data here.
constexpr const char* kFolder = "/usr/lib/python3/dist-packages/skimage/data";

// Public domain or CC0 (scikit-image's skimage/data/_fetchers.py states each licence). Its
// chelsea.png and astronaut.png (also CC0 / public domain) are left out: libpng warns about their
// colour profile on every load.
constexpr const char* kPhotos[] = {"brick.png",  "gravel.png", "grass.png",
                                   "camera.png", "coffee.png", "rocket.jpg"};

}  // namespace

std::string NaturalPhotoFolder() { return kFolder; }

std::vector<std::string> NaturalPhotoFiles() {
  std::vector<std::string> files;
  for (const char* name : kPhotos) {
    const std::filesystem::path p = std::filesystem::path(kFolder) / name;
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) files.push_back(p.string());
  }
  return files;
}

}  // namespace rsslam::sim
