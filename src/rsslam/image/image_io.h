// Loading and saving images through OpenCV (the only place image/ touches cv::Mat).
// Any 8-bit or 16-bit, grey or colour file becomes a float grey image in [0, 255]
// (16-bit values are scaled by 255/65535). Failures are InputError naming the file.
#pragma once

#include <string>

#include "rsslam/image/image.h"

namespace rsslam {

struct LoadedImage {
  ImageF grey;      // intensities in [0, 255]
  int channels = 1; // as stored in the file
  int bit_depth = 8;
};

LoadedImage LoadImageGrey(const std::string& path);

// Writes an 8-bit grey PNG (values rounded and clamped to [0, 255]).
void SaveImagePng8(const ImageF& img, const std::string& path);

// Writes a 16-bit grey PNG of round(value · scale), clamped to [0, 65535] (e.g. depth in metres
// with scale 5000, as TUM RGB-D depth images).
void SaveImagePng16(const ImageF& img, double scale, const std::string& path);

}  // namespace rsslam
