#include "rsslam/tracking/tracking_frame.h"

#include <string>

#include "rsslam/util/error.h"

namespace rsslam {

namespace {

void Interleave(const ImageF& img, TrackingFrameLevel* lv) {
  const int w = img.width(), h = img.height();
  lv->width = w;
  lv->height = h;
  lv->igg.assign(4 * static_cast<size_t>(w) * h, 0.0f);
  if (w < 2 || h < 2) return;
  for (int y = 0; y < h; ++y) {
    const float* r = img.row(y);
    const float* up = img.row(y > 0 ? y - 1 : y);
    const float* dn = img.row(y < h - 1 ? y + 1 : y);
    const float ys = (y > 0 && y < h - 1) ? 0.5f : 1.0f;
    float* o = lv->igg.data() + 4 * static_cast<size_t>(y) * w;
    o[0] = r[0];
    o[1] = r[1] - r[0];
    o[2] = ys * (dn[0] - up[0]);
    for (int x = 1; x < w - 1; ++x) {
      o[4 * x] = r[x];
      o[4 * x + 1] = 0.5f * (r[x + 1] - r[x - 1]);
      o[4 * x + 2] = ys * (dn[x] - up[x]);
    }
    o[4 * (w - 1)] = r[w - 1];
    o[4 * (w - 1) + 1] = r[w - 1] - r[w - 2];
    o[4 * (w - 1) + 2] = ys * (dn[w - 1] - up[w - 1]);
  }
}

void InterleaveWith(const ImageF& img, const ImageF& gx, const ImageF& gy, TrackingFrameLevel* lv) {
  const int w = img.width(), h = img.height();
  lv->width = w;
  lv->height = h;
  lv->igg.assign(4 * static_cast<size_t>(w) * h, 0.0f);
  for (int y = 0; y < h; ++y) {
    float* o = lv->igg.data() + 4 * static_cast<size_t>(y) * w;
    for (int x = 0; x < w; ++x) {
      o[4 * x] = img(x, y);
      o[4 * x + 1] = gx(x, y);
      o[4 * x + 2] = gy(x, y);
    }
  }
}

}  // namespace

TrackingFrame TrackingFrame::Build(const Frame& frame, int first_level) {
  const int num_levels = frame.num_levels();
  if (num_levels < 1 || first_level < 0 || first_level >= num_levels) {
    throw InputError("", 0, "tracking frame: need 0 <= first_level < the frame's pyramid levels");
  }
  const bool have_gradients = static_cast<int>(frame.gx.size()) == num_levels &&
                              static_cast<int>(frame.gy.size()) == num_levels;
  TrackingFrame f;
  f.levels_.resize(num_levels);
  for (int l = 0; l < num_levels; ++l) {
    TrackingFrameLevel& lv = f.levels_[l];
    lv.camera = frame.camera.AtLevel(l);
    const ImageF& img = frame.image(l);
    if (l < first_level) {
      lv.width = img.width();
      lv.height = img.height();
    } else if (have_gradients && frame.gx[l].SameSize(img) && frame.gy[l].SameSize(img)) {
      InterleaveWith(img, frame.gx[l], frame.gy[l], &lv);
    } else {
      Interleave(img, &lv);
    }
  }
  return f;
}

TrackingFrame TrackingFrame::Build(const ImageF& image, const PinholeCamera& camera,
                                   int num_levels, int first_level) {
  if (const std::string p = camera.Problem(); !p.empty()) {
    throw InputError("", 0, "tracking frame: camera: " + p);
  }
  if (image.width() != camera.width || image.height() != camera.height) {
    throw InputError("", 0, "tracking frame: image is " + std::to_string(image.width()) + "x" +
                                std::to_string(image.height()) + " but the camera is " +
                                std::to_string(camera.width) + "x" +
                                std::to_string(camera.height));
  }
  if (num_levels < 1 || first_level < 0 || first_level >= num_levels) {
    throw InputError("", 0, "tracking frame: need 0 <= first_level < num_levels");
  }
  TrackingFrame f;
  f.levels_.resize(num_levels);
  ImageF img = image;
  for (int l = 0; l < num_levels; ++l) {
    if (l > 0) img = Downsample2x2(img);
    f.levels_[l].camera = camera.AtLevel(l);
    if (l >= first_level) {
      Interleave(img, &f.levels_[l]);
    } else {
      f.levels_[l].width = img.width();
      f.levels_[l].height = img.height();
    }
  }
  return f;
}

size_t TrackingFrame::MemoryBytes() const {
  size_t bytes = levels_.capacity() * sizeof(TrackingFrameLevel);
  for (const TrackingFrameLevel& lv : levels_) bytes += lv.igg.capacity() * sizeof(float);
  return bytes;
}

}  // namespace rsslam
