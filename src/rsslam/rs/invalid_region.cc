#include "rsslam/rs/invalid_region.h"

#include <algorithm>
#include <limits>

#include "rsslam/util/error.h"

namespace rsslam::rs {

namespace {

// Summed-area table of the invalid pixels: count of invalid in [0, x) × [0, y).
std::vector<int> InvalidIntegral(const std::vector<uint8_t>& valid, int w, int h) {
  std::vector<int> s(static_cast<size_t>(w + 1) * (h + 1), 0);
  for (int y = 0; y < h; ++y) {
    int row = 0;
    for (int x = 0; x < w; ++x) {
      row += valid[static_cast<size_t>(y) * w + x] ? 0 : 1;
      s[static_cast<size_t>(y + 1) * (w + 1) + x + 1] =
          s[static_cast<size_t>(y) * (w + 1) + x + 1] + row;
    }
  }
  return s;
}

int CountInBox(const std::vector<int>& s, int w, int h, int x0, int y0, int x1, int y1) {
  x0 = std::clamp(x0, 0, w);
  x1 = std::clamp(x1, 0, w);
  y0 = std::clamp(y0, 0, h);
  y1 = std::clamp(y1, 0, h);
  if (x1 <= x0 || y1 <= y0) return 0;
  const size_t W = static_cast<size_t>(w) + 1;
  return s[y1 * W + x1] - s[y0 * W + x1] - s[y1 * W + x0] + s[y0 * W + x0];
}

}  // namespace

std::vector<std::vector<uint8_t>> InvalidMaskPyramid(const std::vector<uint8_t>& valid_level0,
                                                     int width, int height, int num_levels,
                                                     int margin_px) {
  std::vector<std::vector<uint8_t>> out;
  if (valid_level0.empty()) return out;
  RSSLAM_CHECK(valid_level0.size() == static_cast<size_t>(width) * height && num_levels >= 1 &&
               margin_px >= 0);
  const std::vector<int> s = InvalidIntegral(valid_level0, width, height);
  if (s.back() == 0) return out;  // nothing invalid
  out.resize(num_levels);
  for (int l = 0; l < num_levels; ++l) {
    const int scale = 1 << l;
    const int wl = width >> l, hl = height >> l;
    std::vector<uint8_t>& m = out[l];
    m.assign(static_cast<size_t>(wl) * hl, 0);
    for (int y = 0; y < hl; ++y) {
      for (int x = 0; x < wl; ++x) {
        const int x0 = (x - margin_px) * scale, x1 = (x + 1 + margin_px) * scale;
        const int y0 = (y - margin_px) * scale, y1 = (y + 1 + margin_px) * scale;
        m[static_cast<size_t>(y) * wl + x] =
            CountInBox(s, width, height, x0, y0, x1, y1) > 0 ? 1 : 0;
      }
    }
  }
  return out;
}

void SuppressInvalidPixels(const std::vector<uint8_t>& valid_level0, int margin_px, Frame* frame) {
  if (valid_level0.empty() || frame->gx.empty()) return;
  const int w = frame->image(0).width(), h = frame->image(0).height();
  const int levels = std::min<int>(frame->num_levels(), static_cast<int>(frame->gx.size()));
  const auto masks = InvalidMaskPyramid(valid_level0, w, h, levels, margin_px);
  if (masks.empty()) return;
  for (int l = 0; l < levels; ++l) {
    ImageF& gx = frame->gx[l];
    ImageF& gy = frame->gy[l];
    const int wl = gx.width(), hl = gx.height();
    RSSLAM_CHECK(static_cast<size_t>(wl) * hl == masks[l].size());
    for (int y = 0; y < hl; ++y) {
      const uint8_t* m = masks[l].data() + static_cast<size_t>(y) * wl;
      float* rx = gx.row(y);
      float* ry = gy.row(y);
      for (int x = 0; x < wl; ++x) {
        if (m[x]) rx[x] = ry[x] = 0.0f;
      }
    }
  }
}

Frame FrameForTracking(const Frame& frame, const std::vector<uint8_t>& valid_level0) {
  Frame out = frame;
  if (valid_level0.empty()) return out;
  const int w = frame.image(0).width(), h = frame.image(0).height();
  const auto masks = InvalidMaskPyramid(valid_level0, w, h, frame.num_levels(), 0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t l = 0; l < masks.size(); ++l) {
    ImageF& im = out.pyramid.levels[l];
    const int wl = im.width();
    RSSLAM_CHECK(static_cast<size_t>(wl) * im.height() == masks[l].size());
    for (int y = 0; y < im.height(); ++y) {
      const uint8_t* m = masks[l].data() + static_cast<size_t>(y) * wl;
      float* r = im.row(y);
      for (int x = 0; x < wl; ++x) {
        if (m[x]) r[x] = nan;
      }
    }
  }
  return out;
}

int DropInvalidDepth(const std::vector<uint8_t>& valid_level0, int margin_px, DepthMap* depth) {
  if (valid_level0.empty()) return 0;
  const auto masks = InvalidMaskPyramid(valid_level0, depth->width, depth->height, 1, margin_px);
  if (masks.empty()) return 0;
  int dropped = 0;
  for (size_t i = 0; i < masks[0].size(); ++i) {
    if (masks[0][i] && depth->valid[i]) {
      depth->valid[i] = 0;
      ++dropped;
    }
  }
  return dropped;
}

}  // namespace rsslam::rs
