// The files of the report page (apps/rsslam/view/) and Debian's three.js, built into rsslam by
// cmake/EmbedFiles.cmake (the generated view_assets.cc), so the binary needs no data folder.
#pragma once

#include <cstddef>

namespace rsslam::app {

struct ViewAsset {
  const char* name;  // file name in the report folder
  const unsigned char* data;
  size_t size;
};

extern const ViewAsset kViewAssets[];
extern const size_t kViewAssetCount;

}  // namespace rsslam::app
