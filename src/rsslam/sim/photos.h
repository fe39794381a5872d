// Natural textures: photographs under a free licence that a Debian package installs, found where
// the package puts them. scikit-image's sample images (package python3-skimage, installed by
// scripts/install-deps.sh); only those released into the public domain or under CC0 are used
// (docs/real-motion-twins.md lists them with their authors). Absent files are skipped, so a
// machine without the package gets an empty list and the caller falls back to procedural
// textures.
#pragma once

#include <string>
#include <vector>

namespace rsslam::sim {

// The photos present on this machine, in a fixed order (the same scene on every machine that
// has them all).
std::vector<std::string> NaturalPhotoFiles();

// Where NaturalPhotoFiles() looks (for the message when none is found).
std::string NaturalPhotoFolder();

}  // namespace rsslam::sim
