#include "rsslam/map/compact_keyframe.h"

#include <cmath>
#include <cstring>

namespace rsslam {
namespace {

// Any bit set, so that -0.0 and NaN payloads are kept too.
bool NonZero(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof(bits));
  return bits != 0;
}

bool PixelHasState(const DepthMap& d, size_t i) {
  return d.valid[i] || d.validity[i] || d.blacklist[i] || d.stereo_skip[i] ||
         NonZero(d.idepth[i]) || NonZero(d.idepth_var[i]) || NonZero(d.idepth_smoothed[i]);
}

bool WholeGreyLevels(const ImageF& im) {
  for (int y = 0; y < im.height(); ++y) {
    const float* r = im.row(y);
    for (int x = 0; x < im.width(); ++x) {
      if (!(r[x] >= 0.0f && r[x] <= 255.0f && r[x] == std::floor(r[x]))) return false;
    }
  }
  return true;
}

template <class T>
size_t Bytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

}  // namespace

size_t CompactKeyframe::MemoryBytes() const {
  return Bytes(has_state) + Bytes(idepth) + Bytes(idepth_var) + Bytes(idepth_smoothed) +
         Bytes(valid) + Bytes(validity) + Bytes(stereo_skip) + Bytes(blacklist) + Bytes(image8) +
         Bytes(image_f);
}

CompactKeyframe CompactKeyframe::From(const Keyframe& kf) {
  CompactKeyframe c;
  const DepthMap& d = kf.depth;
  c.width = d.width;
  c.height = d.height;
  c.num_levels = kf.frame.num_levels();
  const size_t n = d.size();
  c.has_state.assign((n + 63) / 64, 0);
  for (size_t i = 0; i < n; ++i) {
    if (!PixelHasState(d, i)) continue;
    c.has_state[i >> 6] |= uint64_t{1} << (i & 63);
    c.idepth.push_back(d.idepth[i]);
    c.idepth_var.push_back(d.idepth_var[i]);
    c.idepth_smoothed.push_back(d.idepth_smoothed[i]);
    c.valid.push_back(d.valid[i]);
    c.validity.push_back(d.validity[i]);
    c.blacklist.push_back(d.blacklist[i]);
    c.stereo_skip.push_back(d.stereo_skip[i]);
  }
  for (auto* v : {&c.idepth, &c.idepth_var, &c.idepth_smoothed}) v->shrink_to_fit();
  for (auto* v : {&c.valid, &c.validity, &c.stereo_skip}) v->shrink_to_fit();
  c.blacklist.shrink_to_fit();
  if (c.num_levels == 0) return c;
  const ImageF& im = kf.frame.image(0);
  c.image_8bit = WholeGreyLevels(im);
  (c.image_8bit ? c.image8.reserve(n) : c.image_f.reserve(n));
  for (int y = 0; y < im.height(); ++y) {
    const float* r = im.row(y);
    for (int x = 0; x < im.width(); ++x) {
      if (c.image_8bit) {
        c.image8.push_back(static_cast<uint8_t>(r[x]));
      } else {
        c.image_f.push_back(r[x]);
      }
    }
  }
  return c;
}

void CompactKeyframe::RestoreInto(Keyframe* kf) const {
  DepthMap& d = kf->depth;
  d.Reset(width, height);
  size_t k = 0;
  for (size_t i = 0; i < d.size(); ++i) {
    if (!HasState(i)) continue;
    d.idepth[i] = idepth[k];
    d.idepth_var[i] = idepth_var[k];
    d.idepth_smoothed[i] = idepth_smoothed[k];
    d.valid[i] = valid[k];
    d.validity[i] = validity[k];
    d.blacklist[i] = blacklist[k];
    d.stereo_skip[i] = stereo_skip[k];
    ++k;
  }
  kf->frame.pyramid.levels.clear();
  kf->frame.ReleaseGradients();
  if (num_levels == 0) return;
  ImageF image(width, height);
  for (int y = 0; y < height; ++y) {
    float* r = image.row(y);
    for (int x = 0; x < width; ++x) r[x] = Intensity(static_cast<size_t>(y) * width + x);
  }
  kf->frame.pyramid = ImagePyramid::Build(image, num_levels);
}

}  // namespace rsslam
