#include "rsslam/image/image_io.h"

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace rsslam {

LoadedImage LoadImageGrey(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path, 0, "image file does not exist");
  cv::Mat m;
  try {
    m = cv::imread(path, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, std::string("cannot decode image: ") + e.what());
  }
  if (m.empty()) throw InputError(path, 0, "cannot decode image (truncated, empty or not an image)");
  LoadedImage out;
  out.channels = m.channels();
  if (m.channels() == 3) {
    cv::cvtColor(m, m, cv::COLOR_BGR2GRAY);
  } else if (m.channels() == 4) {
    cv::cvtColor(m, m, cv::COLOR_BGRA2GRAY);
  } else if (m.channels() != 1) {
    throw InputError(path, 0, "expected a grey or colour image, found " +
                                  std::to_string(m.channels()) + " channels");
  }
  double scale = 1.0;
  switch (m.depth()) {
    case CV_8U: out.bit_depth = 8; break;
    case CV_16U: out.bit_depth = 16; scale = 255.0 / 65535.0; break;
    default: throw InputError(path, 0, "expected an 8-bit or 16-bit image");
  }
  cv::Mat f;
  m.convertTo(f, CV_32F, scale);
  out.grey.Reset(f.cols, f.rows);
  for (int y = 0; y < f.rows; ++y) {
    const float* src = f.ptr<float>(y);
    std::copy(src, src + f.cols, out.grey.row(y));
  }
  return out;
}

void SaveImagePng8(const ImageF& img, const std::string& path) {
  cv::Mat m(img.height(), img.width(), CV_8UC1);
  for (int y = 0; y < img.height(); ++y) {
    const float* r = img.row(y);
    uint8_t* o = m.ptr<uint8_t>(y);
    for (int x = 0; x < img.width(); ++x) {
      const float v = std::round(r[x]);
      o[x] = static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
    }
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, m);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(path, 0, "cannot write image (is the folder writable?)");
}

void SaveImagePng16(const ImageF& img, double scale, const std::string& path) {
  cv::Mat m(img.height(), img.width(), CV_16UC1);
  for (int y = 0; y < img.height(); ++y) {
    const float* r = img.row(y);
    uint16_t* o = m.ptr<uint16_t>(y);
    for (int x = 0; x < img.width(); ++x) {
      const double v = std::round(r[x] * scale);
      o[x] = static_cast<uint16_t>(v < 0 ? 0 : (v > 65535 ? 65535 : v));
    }
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, m);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) throw InputError(path, 0, "cannot write image (is the folder writable?)");
}

}  // namespace rsslam
